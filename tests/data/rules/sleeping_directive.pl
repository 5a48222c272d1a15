% A rules file whose directive blocks in a foreign call (sleep/1 is not interrupted by the rule
% time limit): kpmp must still end, with exit code 2, at the reasoning's overall budget.
:- sleep(120).

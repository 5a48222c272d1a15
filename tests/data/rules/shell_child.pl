% A rules file whose directive starts a child process that blocks (shell/1 is not interrupted by
% the rule time limit): the overall budget ends kpmp with exit code 2, and the child with it.
:- shell('sleep 4711').

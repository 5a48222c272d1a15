% A rules file whose directive asserts facts without end: well within the rule time limit it
% would take all of the machine's memory; kpmp must end with exit code 2 at the reasoning's
% memory limit.
:- forall(between(1, inf, I), assertz(junk(I, "a fact of some length, so that memory grows fast"))).

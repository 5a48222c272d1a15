% A rules file whose directive prints a 300000-deep term: SWI-Prolog's writer recurses in C on
% the term's depth, so this overflows the C stack. kpmp must report it (exit 2), not crash.
:- length(L, 300000), foldl([_, A, f(A)]>>true, L, x, T), print(T).

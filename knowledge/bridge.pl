/*  kpmp's side of the C++/Prolog bridge (compiled into the kpmp_knowledge library; not a user
    file). reasoner.cpp calls kpmp_reason/2 once per reasoning call. It

      1. empties the RDF store and loads the ontology (and the user's individuals, if named),
      2. asserts the scene's robot and objects as individuals (unless the individuals file gives
         them),
      3. checks that every class an object is asserted to be is a class of the ontology,
      4. consults the rules file afresh into a new module,
      5. calls the Algorithm 1 predicates there, each under a time limit,

    and returns K_m as a plain term, or kpmp_failed(File, Line, Message) naming the file at
    fault. Messages Prolog would print while loading a file are captured instead (message_hook),
    so nothing reaches the terminal and nothing waits for input.
*/
:- module(kpmp_bridge, [kpmp_reason/2, kpmp_init/0]).

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(uri)).
:- use_module(library(error)).
:- use_module(library(sgml)).
:- use_module(library(isub)).

:- rdf_register_prefix(kpmp, 'http://kpmp.org/ontology/kpmp.owl#', [force(true)]).
:- rdf_register_prefix(scene, 'http://kpmp.org/scene#', [force(true)]).

scene_namespace('http://kpmp.org/scene#').

%   The rule predicates reasoner.cpp relies on, with their arities.
required_rule(compute_target_region/2).
required_rule(objects_in_target_region/2).
required_rule(object_class/2).
required_rule(compute_manipulation_regions/2).

%   Classes the bridge asserts individuals of; an ontology without them cannot describe a scene.
required_class('Robot').
required_class('Gripper').
required_class('ArmJoint').
required_class('FingerJoint').
required_class('Link').
required_class('CollisionPrimitive').
required_class('Table').
required_class('FixedObject').
required_class('ManipulatableObject').
required_class('TargetObject').
required_class('ShapedObject').


                 /*******************************************
                  *  Capturing messages                     *
                  *******************************************/

:- dynamic capturing/1, captured/2.

:- multifile user:message_hook/3.
:- dynamic user:message_hook/3.

%   While capturing(File) holds, error messages are recorded, warnings are dropped (rules files
%   and ontologies are often lint-dirty; only errors make them unusable).
user:message_hook(Term, Kind, _Lines) :-
    capturing(_),
    (   Kind == error
    ->  message_line(Term, Line),
        term_message(Term, Text),
        assertz(captured(Line, Text))
    ;   Kind == warning
    ;   Kind == informational
    ;   Kind == silent
    ).

term_message(Term0, Text) :-
    shallow(Term0, 12, Term),
    (   catch(message_to_codes(Term, Codes), _, fail)
    ->  string_codes(Text0, Codes),
        split_string(Text0, "\n", " ", Lines0),
        exclude(==(""), Lines0, Lines),
        one_line(Lines, Text1),
        strip_location(Text1, Text)
    ;   term_string(Term, Text)
    ).

%   A message in one line, so that an error stays "file:line: key: message": its first line, and
%   for a stack overflow the innermost frame of the recursion Prolog suspects (the rest is a
%   backtrace of that frame).
one_line([], "").
one_line([First|Rest], Text) :-
    (   append(_, [Head, Frame|_], Rest),
        sub_string(Head, _, _, _, "non-terminating recursion")
    ->  split_string(Frame, "]", " ", Parts),
        last(Parts, Goal0),
        (   sub_string(Goal0, B, _, A, ":"), sub_string(Goal0, 0, B, _, M),
            sub_atom(M, 0, _, _, kpmp_rules_)
        ->  sub_string(Goal0, _, A, 0, Goal)
        ;   Goal = Goal0
        ),
        format(string(Text), "~s (possible non-terminating recursion in ~s)", [First, Goal])
    ;   Text = First
    ).

%   "File:Line:Col: Syntax error: ..." -> "Syntax error: ...": the location travels separately.
strip_location(Text, Stripped) :-
    (   sub_string(Text, B, _, A, ": "),
        sub_string(Text, 0, B, _, Loc),
        split_string(Loc, ":", "", Parts),
        append([_File|_], [L], Parts),
        number_string(_, L)
    ->  sub_string(Text, _, A, 0, Stripped)
    ;   Stripped = Text
    ).

message_to_codes(Term, Codes) :-
    '$messages':translate_message(Term, Lines, []),
    with_output_to(codes(Codes), print_message_lines(current_output, '', Lines)).

%   message_line(+Term, -Pos): pos(Line, Column) (1-based) where the message says, or the line
%   being loaded, or 0 when unknown.
message_line(error(_, file(_, Line, LinePos, _)), pos(Line, Col)) :-
    integer(Line), !,
    ( integer(LinePos) -> Col is LinePos + 1 ; Col = 0 ).
message_line(error(_, stream(_, Line, LinePos, _)), pos(Line, Col)) :-
    integer(Line), !,
    ( integer(LinePos) -> Col is LinePos + 1 ; Col = 0 ).
message_line(_, Line) :- source_location(_, Line), integer(Line), !.
message_line(_, 0).

%!  with_capture(+File, :Goal) is det.
%   Runs Goal once. An exception, a failure or an error message printed meanwhile throws
%   kpmp_failed(File, Line, Message).
with_capture(File, Goal) :-
    retractall(captured(_, _)),
    setup_call_cleanup(
        asserta(capturing(File)),
        (   catch(Goal, E, true) -> Ok = true ; Ok = false ),
        retractall(capturing(_))),
    (   nonvar(E), E = kpmp_failed(_, _, _)
    ->  throw(E)
    ;   nonvar(E)
    ->  message_line(E, Line), term_message(E, Msg),
        throw(kpmp_failed(File, Line, Msg))
    ;   Ok == false
    ->  throw(kpmp_failed(File, 0, "loading failed"))
    ;   captured(Line1, Msg1)
    ->  throw(kpmp_failed(File, Line1, Msg1))
    ;   true
    ).

fail_with(File, Line, Fmt, Args) :-
    maplist(shallow, Args, Short),
    format(string(Msg), Fmt, Short),
    throw(kpmp_failed(File, Line, Msg)).

%!  shallow(+Term, -Shallow) is det.
%   Term for a message: subterms below depth 6 become '...', texts beyond 200 characters are
%   cut. Rules and files hand over terms of any size; a message needs their outline, and writing
%   a 100000-deep term is a C-stack overflow in SWI-Prolog's writer.
shallow(T, S) :- shallow(T, 6, S).

shallow(T, _, T) :- var(T), !.
shallow(T, _, S) :- ( atom(T) ; string(T) ), !, short_text(T, S).
shallow(T, _, T) :- atomic(T), !.
shallow(_, 0, '...') :- !.
%   A dict (a stack overflow's context is one) keeps its tag and first 8 keys; its name is no text.
shallow(T, D, S) :-
    is_dict(T), !,
    dict_pairs(T, Tag, Pairs),
    D1 is D - 1,
    length(Pairs, N),
    Keep is min(N, 8),
    length(Kept, Keep),
    append(Kept, _, Pairs),
    findall(K-V, ( member(K-V0, Kept), shallow(V0, D1, V) ), Short),
    dict_pairs(S, Tag, Short).
shallow(T, D, S) :-
    compound_name_arity(T, Name, Arity),
    short_text(Name, Short),
    D1 is D - 1,
    Keep is min(Arity, 8),
    shallow_args(1, Keep, T, D1, Args0),
    ( Arity > Keep -> append(Args0, ['...'], Args) ; Args = Args0 ),
    (   Args == []
    ->  compound_name_arity(S, Short, 0)
    ;   S =.. [Short|Args]
    ).

shallow_args(I, N, _, _, []) :- I > N, !.
shallow_args(I, N, T, D, [A|As]) :-
    arg(I, T, A0),
    shallow(A0, D, A),
    I1 is I + 1,
    shallow_args(I1, N, T, D, As).

short_text(T, T) :- atom_length(T, N), N =< 200, !.
short_text(T, S) :-
    sub_atom(T, 0, 200, _, P),
    ( atom(T) -> atom_concat(P, '...', S) ; atom_string(P, P1), string_concat(P1, "...", S) ).


                 /*******************************************
                  *  Entry point                            *
                  *******************************************/

%!  kpmp_init is det.
%   Called once after this module is loaded: standard input becomes an empty stream, so a rule
%   that reads (or a debugger prompt) gets end-of-file instead of waiting for the terminal.
%   The debugger is never started on an error either (it would prompt on the terminal).
kpmp_init :-
    open_string("", In),
    set_stream(In, alias(user_input)),
    % Rules that write to user_output explicitly would land in kpmp's stdout (which may be JSON).
    set_stream(user_error, alias(user_output)),
    set_prolog_flag(debug_on_error, false),
    bridge_clauses_hash(Hash),
    retractall(bridge_hash(_)),
    assertz(bridge_hash(Hash)),  % a fact, not a global variable: those are per thread
    at_halt(halt_guard).

:- dynamic bridge_hash/1.

%   While a rules file loads, a clause for a predicate of this module is refused as it is read
%   (the hash above only sees it afterwards, when the bridge is already replaced for the rest of
%   the process).
:- multifile system:term_expansion/2.
system:term_expansion(Term, _) :-
    nb_current(kpmp_loading_rules, true),
    bridge_clause_head(Term, Name/Arity),
    throw(error(permission_error(modify, static_procedure, kpmp_bridge:Name/Arity), _)).

%   initialization/1,2 goals of a file loaded from a stream never run: refused, not ignored.
system:term_expansion((:- Directive), _) :-
    nb_current(kpmp_loading_rules, true),
    nonvar(Directive),
    ( Directive = initialization(_) ; Directive = initialization(_, _) ),
    functor(Directive, Name, Arity),
    format(atom(PI), '~w/~w', [Name, Arity]),  % an atom: printed without the operator's brackets
    throw(error(permission_error(use, directive, PI),
                context(_, 'kpmp runs a rules file\'s directives as it reads them and never runs initialization goals: write :- Goal. instead'))).

bridge_clause_head(Term, _) :- var(Term), !, fail.
bridge_clause_head(M:Clause, PI) :- M == kpmp_bridge, !, clause_head_pi(Clause, PI).
bridge_clause_head((Head :- _), PI) :- !, bridge_clause_head(Head, PI).
bridge_clause_head((Head --> _), Name/Arity) :- !,
    bridge_clause_head(Head, Name/A0), Arity is A0 + 2.
bridge_clause_head(M:Head, PI) :- M == kpmp_bridge, clause_head_pi(Head, PI).

clause_head_pi(Clause, PI) :- nonvar(Clause), Clause = (Head :- _), !, clause_head_pi(Head, PI).
clause_head_pi(Head, Name/Arity) :- callable(Head), functor(Head, Name, Arity).

%   bridge_clauses_hash(-Hash): a hash of every static clause of this module. A rules file may
%   write clauses for another module's predicates (`kpmp_bridge:fail_with(_, _, _, _).`), which
%   SWI-Prolog takes as a redefinition: that one switched off every check of the rules' answers.
bridge_clauses_hash(Hash) :-
    findall(Name/Arity-Clauses,
            ( current_predicate(kpmp_bridge:Name/Arity),
              functor(Head, Name, Arity),
              \+ predicate_property(kpmp_bridge:Head, imported_from(_)),
              \+ predicate_property(kpmp_bridge:Head, dynamic),
              findall(Head-Body, catch(clause(kpmp_bridge:Head, Body), _, fail), Clauses) ),
            All),
    msort(All, Sorted),
    variant_sha1(Sorted, Hash).

%   Rules run inside kpmp: halt/0,1 there would end kpmp with the rule's status and no message.
%   While a rules file loads or runs, halt is cancelled (it then fails) and reported afterwards.
%   The guard is a fact, not a global variable (those are per thread): a halt from a thread the
%   rules started is cancelled too.
:- dynamic halt_requested/0, halt_guarded/0, forbidden_called/1.

halt_guard :-
    (   halt_guarded
    ->  assertz(halt_requested),
        cancel_halt('a kpmp rules file called halt')
    ;   true
    ).

%   guarded(+Rules, :Goal): Goal with halt cancelled; succeeds or fails as Goal does, and throws
%   kpmp_failed if Goal tried to halt or called a predicate forbidden_in_rules/1 names (even if
%   it caught the error that call raised).
guarded(Rules, Goal) :-
    retractall(halt_requested),
    retractall(forbidden_called(_)),
    setup_call_cleanup(assertz(halt_guarded),
                       ( catch(Goal, E, true) -> Ok = true ; Ok = false ),
                       retract(halt_guarded)),
    (   halt_requested
    ->  fail_with(Rules, 0, "the rules called halt/0,1; a rules file may not end kpmp", [])
    ;   forbidden_called(PI)
    ->  fail_with(Rules, 0, "the rules called ~w; a rules file may not end or signal kpmp's threads", [PI])
    ;   nonvar(E) -> throw(E)
    ;   Ok == true
    ).

%   Called on kpmp's own thread, these end it (thread_exit/1: kpmp crashed in the query that
%   ran the rule) or run any goal there (thread_signal/2, e.g. thread_exit from a helper).
%   Each rules module gets its own definitions of them that refuse the call.
forbidden_in_rules(thread_exit(_)).
forbidden_in_rules(thread_signal(_, _)).

forbid_in_module(Module) :-
    forall(forbidden_in_rules(Head),
           (   functor(Head, Name, Arity),
               Module:redefine_system_predicate(Head),
               assertz(Module:(Head :- kpmp_bridge:forbidden_call(Name/Arity)))
           )).

forbidden_call(PI) :-
    assertz(forbidden_called(PI)),
    throw(error(permission_error(call, procedure, PI),
                context(_, 'a kpmp rules file may not end or signal kpmp\'s threads'))).

%!  kpmp_reason(+Request, -Result) is det.
%
%   Request = request(Ontology, Individuals, SceneFile, Rules, TimeLimit, Facts, Target)
%     Ontology, Rules: absolute paths; Individuals: path or ''; SceneFile: the scene YAML (or '')
%     for diagnostics of asserted facts; TimeLimit: seconds per rule call; Facts: the scene as
%     robot/4, table/4 and object/8 terms (see assert_fact/2); Target: the target's scene name.
%   Result = km(TargetRegion, InRegionNames, Objects), Objects a list of
%     object(Name, ClassLocalName, Regions) in the order of the object/8 facts; or
%     kpmp_failed(File, Line, Message).
kpmp_reason(Request, Result) :-
    findall(T, thread_property(T, status(_)), Before),
    call_cleanup(catch(reason(Request, Result0), E, true), stop_new_threads(Before)),
    (   var(E) -> Result = Result0
    ;   E = kpmp_failed(_, _, _) -> Result = E
    ;   E = time_limit_exceeded -> Result = kpmp_failed('', 0, "time limit exceeded")
    ;   term_message(E, Msg), Result = kpmp_failed('', 0, Msg)
    ).

%   Threads the rules started outlive the reasoning: one that kept asserting grew kpmp to 2.8 GB
%   while it planned. They are stopped, and waited for up to a second.
stop_new_threads(Before) :-
    % SWI-Prolog's own helper threads (aliases __rdf_GC, __gc, ...) start on demand: not the rules'.
    findall(T, ( thread_property(T, status(running)), \+ memberchk(T, Before), \+ system_thread(T) ), New),
    (   New == [] -> true
    ;   length(New, N),
        format(user_error, "warning: the rules left ~d thread(s) running; kpmp stops them~n", [N]),
        % Its output was the capture of the directive that started it, closed since.
        forall(member(T, New), catch(thread_signal(T, (set_output(user_error), abort)), _, true)),
        wait_stopped(New, 100)
    ),
    forall(( thread_property(T, status(S)), S \== running, \+ memberchk(T, Before),
             thread_property(T, detached(false)) ),
           catch(thread_join(T, _), _, true)).

% SWI-Prolog's own: its helpers' aliases begin with '__' (__rdf_GC), and the atom garbage
% collector's is gc (started when atoms are first collected).
system_thread(T) :-
    catch(thread_property(T, alias(A)), _, fail),
    (   A == gc
    ->  true
    ;   sub_atom(A, 0, _, _, '__')
    ).

wait_stopped(_, 0) :- !.
wait_stopped(Threads, Tries) :-
    (   member(T, Threads), catch(thread_property(T, status(running)), _, fail)
    ->  sleep(0.01),
        Tries1 is Tries - 1,
        wait_stopped(Threads, Tries1)
    ;   true
    ).

reason(request(Ontology, Individuals, SceneFile, Rules, TimeLimit, Facts, TargetName),
       km(TRgn, InNames, Objects)) :-
    rdf_reset_db,
    retractall(individuals_lines_cache(_, _)),
    % For errors of the rules that are the fault of a file describing an individual.
    nb_setval(kpmp_individuals_file, Individuals),
    nb_setval(kpmp_scene_file, SceneFile),
    load_rdf_file(Ontology, ontology),
    check_ontology(Ontology),
    include([F]>>functor(F, object, _), Facts, ObjectFacts),
    % A role class as objects[i].class typed a pushable object as the target or a fixed one,
    % and the rules then gave it no manipulation regions, silently.
    forall(( Individuals == '',
             member(object(Name, _, Class, _, _, _, _, Line), ObjectFacts),
             memberchk(Class, ['FixedObject', 'ManipulatableObject', 'TargetObject']) ),
           fail_with(SceneFile, Line,
                     "object '~w': class ~w is a role; the role is objects[i].role, and class names a shape class (such as Box) or is left out",
                     [Name, Class])),
    (   Individuals == ''
    ->  forall(member(F, Facts), assert_fact(F, scene)),
        Source = SceneFile
    ;   load_rdf_file(Individuals, individuals),
        check_literals(Individuals),
        check_class_cycles(Individuals, individuals),
        check_functional(Individuals),
        check_properties(Individuals),
        % A file that describes only the objects still gets the robot (and table) of the scene.
        (   rdfs_individual_of(_, kpmp:'Robot')
        ->  check_robot_individual(Individuals, Facts)
        ;   forall(member(F, Facts), ( functor(F, robot, _) -> assert_fact(F, scene) ; true ))
        ),
        Source = Individuals
    ),
    maplist(resolve_object(Source, Individuals), ObjectFacts, Pairs),
    check_distinct_individuals(Source, Pairs),
    check_no_extra_objects(Individuals, Pairs),
    check_roles(Individuals, ObjectFacts, Pairs),
    check_geometry(Individuals, SceneFile, ObjectFacts, Pairs),
    check_asserted_regions(Individuals, ObjectFacts, Pairs),
    (   Individuals == '' -> FromScene = true ; FromScene = false ),
    maplist(check_classes(Source, Ontology, FromScene), Pairs),
    maplist(check_disjoint(Source), Pairs),
    (   Individuals == '' -> check_scene_roles(SceneFile, ObjectFacts, Pairs) ; true ),
    memberchk(TargetName-TargetIri-_, Pairs),
    check_target(Source, TargetName, TargetIri),
    process_state(Before),
    load_rules(Rules, TimeLimit, Module),
    require_process_state(Rules, Before),
    rule_call(Rules, Module, TimeLimit, compute_target_region(TargetIri, TRgn)),
    check_region(Rules, compute_target_region, TRgn),
    check_target_in_region(Rules, TargetName, ObjectFacts, TRgn),
    rule_call(Rules, Module, TimeLimit, objects_in_target_region(TRgn, InIris)),
    (   is_list(InIris) -> true
    ;   fail_with(Rules, 0, "objects_in_target_region/2 returned ~q, not a list", [InIris])
    ),
    in_region_names(Rules, Pairs, InIris, InNames),
    maplist(object_knowledge(Rules, Module, TimeLimit), Pairs, Objects),
    require_process_state(Rules, Before).


                 /*******************************************
                  *  Loading                                *
                  *******************************************/

load_rdf_file(File, Graph) :-
    require_regular_file(File),
    % The RDF/XML parser recovers from malformed XML silently (a truncated file still loads);
    % a strict XML parse first turns the first XML error into a message with its line.
    (   starts_with_utf16_bom(File)
    ->  % The entity and literal checks before this read UTF-8: a UTF-16 file would pass them unread.
        fail_with(File, 1, "is UTF-16 (it starts with a UTF-16 byte-order mark); kpmp reads OWL files in UTF-8: convert it (iconv -f UTF-16 -t UTF-8)", [])
    ;   starts_with_bom(File)
    ->  % A UTF-8 byte-order mark is XML, but the parsers read it as text before the root
        % element: read through a stream that drops it (the base IRI stays the file's).
        uri_file_name(Base, File),
        with_capture(File, with_bom_stream(File, In1, load_structure(In1, _, [dialect(xmlns), max_errors(0)]))),
        with_capture(File, with_bom_stream(File, In2, rdf_load(stream(In2), [graph(Graph), base_uri(Base), format(xml),
                                                                            silent(true), cache(false)])))
    ;   with_capture(File, load_structure(File, _, [dialect(xmlns), max_errors(0)])),
        with_capture(File, rdf_load(File, [graph(Graph), format(xml), silent(true), cache(false)]))
    ),
    aggregate_all(count, rdf(_, _, _, Graph), N),
    (   N > 0 -> true
    ;   fail_with(File, 0, "no RDF triples found (is it an OWL file in RDF/XML?)", [])
    ).

starts_with_utf16_bom(File) :-
    setup_call_cleanup(open(File, read, In, [type(binary)]),
                       ( get_byte(In, B0), get_byte(In, B1), ( B0-B1 == 0xFE-0xFF ; B0-B1 == 0xFF-0xFE ) ),
                       close(In)).

starts_with_bom(File) :-
    setup_call_cleanup(open(File, read, In, [type(binary)]),
                       ( get_byte(In, 0xEF), get_byte(In, 0xBB), get_byte(In, 0xBF) ),
                       close(In)).

:- meta_predicate with_bom_stream(+, -, 0).
with_bom_stream(File, In, Goal) :-
    setup_call_cleanup(open(File, read, In, [bom(true)]), Goal, close(In)).

require_regular_file(File) :-
    (   exists_file(File)
    ->  (   size_file(File, 0) -> fail_with(File, 0, "the file is empty", []) ; true )
    ;   exists_directory(File) -> fail_with(File, 0, "is a directory, not a file", [])
    ;   access_file(File, exist) -> fail_with(File, 0, "is not a regular file (a device or a pipe?)", [])
    ;   fail_with(File, 0, "file not found", [])
    ).

%   Literals of the individuals file must fit their property's declared numeric range: a typo or
%   a NaN there is that file's error, reported with its line, not a rule's failure later.
check_literals(File) :-
    forall(( rdf_line(S, P, literal(L), Line),
             rdf(P, rdfs:range, Range),
             numeric_range(Range, Kind) ),
           check_literal(File, Line, S, P, L, Kind)).

numeric_range(R, integer) :- rdf_equal(R, xsd:integer), !.
numeric_range(R, real) :- ( rdf_equal(R, xsd:double) ; rdf_equal(R, xsd:float) ; rdf_equal(R, xsd:decimal) ), !.

check_literal(File, Line, S, P, L, Kind) :-
    (   L = type(_, Lex) -> true ; L = lang(_, Lex) -> true ; Lex = L ),
    (   atom_number(Lex, N), finite_of_kind(Kind, N)
    ->  true
    ;   short_iri(S, SS), short_iri(P, PS),
        fail_with(File, Line, "~w of ~w is \"~w\", not a finite ~w", [PS, SS, Lex, Kind])
    ).

finite_of_kind(integer, N) :- integer(N).
finite_of_kind(real, N) :- number(N), ( float(N) -> float_class(N, C), memberchk(C, [zero, subnormal, normal]) ; true ).

%   A kpmp: property the ontology does not declare is a typo (kpmp:hasManipulationRegon): the
%   rules read only the declared ones, so the value, or the user's manipulation constraint, was
%   dropped without a word. A property the file declares itself is the user's own.
check_properties(File) :-
    forall(( rdf(_, P, _, individuals:_), rdf_global_id(kpmp:Local, P), Local \== '',
             \+ declared_property(P) ),
           (   once(rdf_line(_, P, _, Line)),
               (   closest_property(Local, Best)
               ->  format(atom(Hint), "; did you mean kpmp:~w?", [Best])
               ;   Hint = ''
               ),
               fail_with(File, Line, "kpmp:~w is not a property the ontology declares, so nothing reads it~w",
                         [Local, Hint])
           )).

declared_property(P) :-
    member(Type, [owl:'ObjectProperty', owl:'DatatypeProperty', owl:'AnnotationProperty',
                  owl:'FunctionalProperty', rdf:'Property']),
    rdf_global_id(Type, T),
    rdf(P, rdf:type, T), !.

%   The declared kpmp: property most like Local (library(isub)), if any is alike at all.
closest_property(Local, Best) :-
    findall(S-L, ( declared_property_local(L), isub(Local, L, S, [normalize(true)]) ), Pairs),
    Pairs \== [],
    max_member(Score-Best, Pairs),
    Score > 0.6.

declared_property_local(L) :-
    rdf(P, rdf:type, _), rdf_global_id(kpmp:L, P), L \== '', declared_property(P).

check_ontology(Ontology) :-
    forall(required_class(C),
           (   declared_class_local(C) -> true
           ;   fail_with(Ontology, 0, "the ontology does not declare the class kpmp:~w", [C])
           )),
    check_class_cycles(Ontology, ontology).

%   A cycle of rdfs:subClassOf makes every class on it a subclass of every other: a role class
%   would become a shape class (and one shape class another), and the rules would compute K_m for
%   classes the file never meant. OWL reads a cycle as equivalence; kpmp's classes are distinct.
check_class_cycles(File, Graph) :-
    forall(( rdf(C, rdfs:subClassOf, D, Source), D \== C,
             in_graph(Source, Graph, Line),
             rdf_reachable(D, rdfs:subClassOf, C) ),
           (   short_iri(C, CS), short_iri(D, DS),
               fail_with(File, Line,
                         "~w is a subclass of ~w, which is a subclass of ~w: rdfs:subClassOf has a cycle (kpmp's classes are distinct; remove one of these statements)",
                         [CS, DS, CS])
           )).

%   The graph and line of a triple's source (a stream load records no line).
in_graph(Graph:Line, Graph, Line) :- !.
in_graph(Graph, Graph, 0).

%   rdf_line(?S, ?P, ?O, -Line): a triple of the individuals file, and the line of the element
%   (or attribute) that states it. SWI-Prolog's RDF/XML parser records for every triple the line
%   where its subject's description begins, which left an error a few lines above the value it
%   named; the property is looked up in the file's text from there, before the next subject's
%   description, the line that also holds a literal's text first. The description's line when
%   the text does not show it (a typed node's rdf:type, an entity in the name).
rdf_line(S, P, O, Line) :-
    rdf(S, P, O, individuals:Start),
    (   nb_current(kpmp_individuals_file, File), File \== '',
        individuals_lines(File, Lines),
        iri_local(P, Local), Local \== '',
        (   O = literal(L), literal_text(literal(L), Text), Text \== '',
            statement_line(Lines, Start, Local, Text, Found)
        ->  true
        ;   statement_line(Lines, Start, Local, '', Found)
        )
    ->  Line = Found
    ;   Line = Start
    ).

:- dynamic individuals_lines_cache/2.

%   The file's lines as a term lines(L1, ..., Ln), read once per reasoning (reason/2 clears it).
individuals_lines(File, Lines) :-
    (   individuals_lines_cache(File, Lines)
    ->  true
    ;   catch(read_file_to_string(File, String, [encoding(utf8)]), _, fail),
        split_string(String, "\n", "", Parts),
        Lines =.. [lines | Parts],
        assertz(individuals_lines_cache(File, Lines))
    ).

%   The first line from Start on (at most 400 lines, and not past the next line that begins a
%   description) holding `:Local` as an element or attribute name, and Text when it is not ''.
statement_line(Lines, Start, Local, Text, Line) :-
    functor(Lines, _, N),
    End is min(N, Start + 400),
    between(Start, End, Line),
    arg(Line, Lines, String),
    (   Line > Start, description_start(String)
    ->  !, fail
    ;   names_property(String, Local),
        ( Text == '' -> true ; sub_string(String, _, _, _, Text) )
    ),
    !.

description_start(String) :-
    ( sub_string(String, _, _, _, "rdf:about=") ; sub_string(String, _, _, _, "rdf:ID=") ), !.

names_property(String, Local) :-
    atom_string(Local, L),
    sub_string(String, B, Len, After, L),
    B > 0, Before is B - 1, sub_string(String, Before, 1, _, ":"),
    (   After =:= 0
    ->  true
    ;   Next is B + Len, sub_string(String, Next, 1, _, C), memberchk(C, [" ", ">", "/", "=", "\t", "\r"])
    ),
    !.

declared_class_local(Local) :-
    rdf_global_id(kpmp:Local, Iri),
    declared_class(Iri).

declared_class(Iri) :-
    (   rdf(Iri, rdf:type, owl:'Class')
    ;   rdf(Iri, rdf:type, rdfs:'Class')
    ), !.

%   A fresh module per call, so a rule removed from the file is gone, and predicates of an
%   earlier rules file cannot answer for this one.
load_rules(Rules, TimeLimit, Module) :-
    require_regular_file(Rules),
    flag(kpmp_rules_module, N, N + 1),
    format(atom(Module), 'kpmp_rules_~d', [N]),
    % Loaded from a stream under a new source name each call: SWI-Prolog refuses to load one
    % non-module file into a second module, and would skip a file it considers loaded. The
    % name keeps the file's directory, so relative use_module/1 directives in it still work.
    format(atom(SourceId), '~w#~d', [Rules, N]),
    forbid_in_module(Module),
    % Its directives run now: the rule time limit and the halt guard cover them too.
    guarded(Rules,
            with_capture(Rules,
                         catch(call_with_time_limit(
                                   TimeLimit,
                                   setup_call_cleanup(
                                       open(Rules, read, In, [encoding(utf8)]),
                                       % A directive's prints go to stderr, as a rule's do.
                                       with_output_to(string(Out),
                                                      setup_call_cleanup(
                                                          nb_setval(kpmp_loading_rules, true),
                                                          load_files(Module:SourceId,
                                                                     [stream(In), if(true), redefine_module(true)]),
                                                          nb_setval(kpmp_loading_rules, false))),
                                       close(In))),
                               time_limit_exceeded,
                               fail_with(Rules, 0, "loading the rules file (its directives) did not finish within ~w s",
                                         [TimeLimit])))),
    (   string(Out), Out \== "" -> format(user_error, "~s", [Out]) ; true ),
    % Thrown here, not through fail_with/4: that may be the predicate the rules replaced.
    bridge_clauses_hash(Now),
    (   bridge_hash(Now)
    ->  true
    ;   throw(kpmp_failed(Rules, 0, "the rules file redefines predicates of kpmp's bridge (module kpmp_bridge); a rules file may define only its own predicates"))
    ),
    forall(required_rule(Name/Arity),
           (   functor(Head, Name, Arity),
               predicate_property(Module:Head, defined)
           ->  true
           ;   fail_with(Rules, 0, "the rules file does not define ~w/~w", [Name, Arity])
           )).


                 /*******************************************
                  *  Individuals from the scene             *
                  *******************************************/

%   individual(+Path, -Iri): the IRI of a scene individual from its path segments, e.g.
%   [object, Name]. Each segment is percent-encoded, so an object's name can never produce the
%   IRI of the table, the robot or another object.
individual(Path, Iri) :-
    scene_namespace(NS),
    maplist([Seg, Enc]>>( term_to_atom_text(Seg, A), uri_encoded(segment, A, Enc) ), Path, Encs),
    atomic_list_concat(Encs, '/', Local),
    atom_concat(NS, Local, Iri).

term_to_atom_text(Seg, A) :- ( atom(Seg) -> A = Seg ; format(atom(A), '~w', [Seg]) ).

kpmp(Local, Iri) :- rdf_global_id(kpmp:Local, Iri).

add(S, PLocal, Value, G) :-
    kpmp(PLocal, P),
    (   integer(Value)
    ->  atom_number(Lex, Value),
        rdf_assert(S, P, literal(type(xsd:integer, Lex)), G)
    ;   number(Value)
    ->  Num is float(Value),
        format(atom(Lex), '~w', [Num]),   % shortest text that reads back to the same double
        rdf_assert(S, P, literal(type(xsd:double, Lex)), G)
    ;   atom_string(A, Value),
        rdf_assert(S, P, literal(type(xsd:string, A)), G)
    ).

is_a(S, ClassLocal, G) :-
    kpmp(ClassLocal, C),
    rdf_assert(S, rdf:type, C, G).

link(S, PLocal, O, G) :-
    kpmp(PLocal, P),
    rdf_assert(S, P, O, G).

%!  assert_fact(+Fact, +Graph) is det.
%   robot(Name, Pose, gripper(Aperture, MaxAperture, FingerLength, FingerWidth, FingerThickness),
%         Joints, Links): Joints = [joint(Name, Class, Index, Lower, Upper, Velocity, Effort)],
%         Links = [link(Name, Mass, [prim(Shape, Pose)...])]; a gripper value may be `none`.
%   table(Size, Pose, Friction, Line), object(Name, Role, Class, Shape, Pose, Mass, Friction, Line)
%   Shape = box(SX, SY, SZ) | cylinder(R, L) | sphere(R) | capsule(R, L) (m);
%   Pose = pose(X, Y, Z, QX, QY, QZ, QW) (world frame; link primitives: link frame).
assert_fact(robot(Name, Pose, gripper(A, MaxA, FL, FW, FT), Joints, Links), G) :-
    individual([robot, Name], R),
    is_a(R, 'Robot', G),
    add(R, hasName, Name, G),
    add_pose(R, Pose, G),
    individual([robot, Name, gripper], Gr),
    is_a(Gr, 'Gripper', G),
    link(R, hasGripper, Gr, G),
    forall(member(P-V, [hasAperture-A, hasMaxAperture-MaxA, hasFingerLength-FL,
                        hasFingerWidth-FW, hasFingerThickness-FT]),
           ( V == none -> true ; add(Gr, P, V, G) )),
    forall(member(joint(JN, Class, Index, Lo, Up, Vel, Eff), Joints),
           (   individual([robot, Name, joint, JN], J),
               is_a(J, Class, G),
               link(R, hasJoint, J, G),
               add(J, hasName, JN, G),
               add(J, hasIndex, Index, G),
               ( Lo == none -> true ; add(J, hasLowerLimit, Lo, G) ),  % none: continuous
               ( Up == none -> true ; add(J, hasUpperLimit, Up, G) ),
               add(J, hasVelocityLimit, Vel, G),
               add(J, hasEffortLimit, Eff, G)
           )),
    forall(member(link(LN, Mass, Prims), Links),
           (   individual([robot, Name, link, LN], L),
               is_a(L, 'Link', G),
               link(R, hasLink, L, G),
               add(L, hasName, LN, G),
               ( Mass == none -> true ; add(L, hasMass, Mass, G) ),
               forall(nth0(I, Prims, prim(Shape, PPose)),
                      (   individual([robot, Name, link, LN, collision, I], Pr),
                          is_a(Pr, 'CollisionPrimitive', G),
                          link(L, hasCollisionPrimitive, Pr, G),
                          add_shape(Pr, Shape, G),
                          add_pose(Pr, PPose, G)
                      ))
           )).
assert_fact(table(Size, Pose, Friction, _Line), G) :-
    individual([table], T),
    is_a(T, 'Table', G),
    add(T, hasName, table, G),
    add_shape(T, Size, G),
    add_pose(T, Pose, G),
    add(T, hasFriction, Friction, G).
assert_fact(object(Name, Role, Class, Shape, Pose, Mass, Friction, _Line), G) :-
    individual([object, Name], O),
    is_a(O, Role, G),
    (   Class == '' -> true ; is_a(O, Class, G) ),
    add(O, hasName, Name, G),
    add_shape(O, Shape, G),
    add_pose(O, Pose, G),
    (   Role == 'FixedObject' -> true ; add(O, hasMass, Mass, G) ),
    add(O, hasFriction, Friction, G),
    individual([table], T),
    link(O, supportedBy, T, G).

add_pose(S, pose(X, Y, Z, QX, QY, QZ, QW), G) :-
    forall(member(P-V, [hasPositionX-X, hasPositionY-Y, hasPositionZ-Z, hasOrientationX-QX,
                        hasOrientationY-QY, hasOrientationZ-QZ, hasOrientationW-QW]),
           add(S, P, V, G)).

add_shape(S, box(SX, SY, SZ), G) :-
    add(S, hasShapeType, box, G),
    add(S, hasSizeX, SX, G), add(S, hasSizeY, SY, G), add(S, hasSizeZ, SZ, G).
add_shape(S, cylinder(R, L), G) :-
    add(S, hasShapeType, cylinder, G), add(S, hasRadius, R, G), add(S, hasLength, L, G).
add_shape(S, capsule(R, L), G) :-
    add(S, hasShapeType, capsule, G), add(S, hasRadius, R, G), add(S, hasLength, L, G).
add_shape(S, sphere(R), G) :-
    add(S, hasShapeType, sphere, G), add(S, hasRadius, R, G).


                 /*******************************************
                  *  Scene objects <-> individuals          *
                  *******************************************/

%   resolve_object(+Source, +Individuals, +ObjectFact, -Name-Iri-Line)
resolve_object(_, '', Fact, Name-Iri-Line) :- !,
    arg(1, Fact, Name),
    arg(8, Fact, Line),
    individual([object, Name], Iri).
resolve_object(Source, _, Fact, Name-Iri-0) :-
    arg(1, Fact, Name),
    (   named_individual(Name, Iri)
    ->  (   kpmp(hasName, P),
            findall(I, ( rdf(I, P, Lit), literal_text(Lit, Text), atom_string(Name, Text) ), Named),
            sort(Named, [A, B | _])
        ->  fail_with(Source, 0, "individuals ~w and ~w both have kpmp:hasName \"~w\"; each scene object needs exactly one",
                      [A, B, Name])
        ;   true
        )
    ;   fail_with(Source, 0,
                  "no individual for scene object '~w' (give it kpmp:hasName \"~w\")",
                  [Name, Name])
    ).

%   Two scene objects described by one individual would share one pose, shape and set of regions
%   in the rules while the physics moves two bodies.
check_distinct_individuals(Source, Pairs) :-
    forall(( select(N1-I-_, Pairs, Rest), memberchk(N2-I-_, Rest), N1 @< N2 ),
           fail_with(Source, 0, "scene objects '~w' and '~w' are both the individual ~w; each needs its own",
                     [N1, N2, I])).

%   A property the ontology declares owl:FunctionalProperty (hasName, a pose or size component,
%   a mass...) takes one value per individual; with two, the rules would read whichever comes
%   first and name the individual after one scene object while sizing it after another.
check_functional(File) :-
    forall(( rdf(P, rdf:type, owl:'FunctionalProperty'),
             rdf_line(S, P, literal(L1), Line1),
             rdf_line(S, P, literal(L2), Line2),
             literal_key(L1, K1), literal_key(L2, K2), K1 @< K2 ),
           (   short_iri(S, SS), short_iri(P, SP),
               literal_text(literal(L1), T1), literal_text(literal(L2), T2),
               Line is max(Line1, Line2),   % the element of the individual that gives the second
               fail_with(File, Line,
                         "~w has two values of ~w, \"~w\" and \"~w\"; the ontology declares it an owl:FunctionalProperty, one value per individual",
                         [SS, SP, T1, T2])
           )).

%   Numbers compare by value ("0.1" and "0.10" are one value), other literals by their text.
literal_key(L, Key) :-
    literal_text(literal(L), Text),
    (   catch(atom_number(Text, N), _, fail) -> Key is float(N) ; atom_string(Text, Key) ).

%   The rules size the target region by the gripper, and the goal region and the physics use the
%   robot of the scene (URDF and run file): a robot individual of the file must be that robot.
%   Its gripper values must agree within a millimetre, its base position within a centimetre.
check_robot_individual(File, Facts) :-
    findall(R, rdfs_individual_of(R, kpmp:'Robot'), Rs0),
    sort(Rs0, Rs),
    (   Rs = [A, B | _]
    ->  fail_with(File, 0, "individuals ~w and ~w are both a kpmp:Robot; the scene has one robot", [A, B])
    ;   true
    ),
    Rs = [R],
    (   member(robot(Name, pose(X, Y, Z, _, _, _, _), gripper(Ap, MaxAp, FL, FW, FT), _, _), Facts)
    ->  format(atom(What), "the scene's robot '~w' (its URDF and scene file)", [Name]),
        forall(member(P-V, [hasPositionX-X, hasPositionY-Y, hasPositionZ-Z]),
               check_value(File, What, R, P, V, 0.01)),
        kpmp(hasGripper, HG),
        forall(rdf(R, HG, G),
               forall(( member(P-V, [hasAperture-Ap, hasMaxAperture-MaxAp, hasFingerLength-FL,
                                     hasFingerWidth-FW, hasFingerThickness-FT]),
                        V \== none ),
                      check_value(File, What, G, P, V, 0.001)))
    ;   true
    ).

%   An individual of the file is a scene object by its kpmp:hasName, else by its IRI's local name.
named_individual(Name, Iri) :-
    kpmp(hasName, P),
    rdf(Iri, P, Lit),
    literal_text(Lit, Text),
    atom_string(Name, Text), !.
named_individual(Name, Iri) :-
    rdfs_individual_of(Iri, kpmp:'Obstacle'),
    iri_local(Iri, Name), !.

iri_local(Iri, Local) :-
    (   sub_atom(Iri, B, 1, _, '#') -> true
    ;   findall(B0, sub_atom(Iri, B0, 1, _, '/'), Bs), last(Bs, B)
    ),
    B1 is B + 1,
    sub_atom(Iri, B1, _, 0, Local).

literal_text(literal(type(_, T)), T) :- !.
literal_text(literal(lang(_, T)), T) :- !.
literal_text(literal(T), T).

%   A manipulatable individual the scene does not know would be planned around without physics.
check_no_extra_objects('', _) :- !.
check_no_extra_objects(Individuals, Pairs) :-
    forall(rdfs_individual_of(I, kpmp:'ManipulatableObject'),
           (   memberchk(_-I-_, Pairs) -> true
           ;   fail_with(Individuals, 0,
                         "individual ~w is a kpmp:ManipulatableObject but no object of the scene",
                         [I])
           )).

%   An individuals file describes the scene's objects, and the physics takes their roles from the
%   scene: each individual must have the scene's role class (FixedObject, ManipulatableObject,
%   TargetObject, the last a subclass of the second) and none that contradicts it. Otherwise the
%   planner would give a fixed object manipulation regions and uncertainty, or drop a movable one
%   from the uncertain set.
check_roles('', _, _) :- !.
check_roles(File, ObjectFacts, Pairs) :-
    forall(( member(F, ObjectFacts), arg(1, F, Name), arg(2, F, Role),
             memberchk(Name-Iri-_, Pairs) ),
           check_role(File, Name, Iri, Role)).

check_role(File, Name, Iri, Role) :-
    kpmp(Role, Want),
    (   rdfs_individual_of(Iri, Want) -> true
    ;   fail_with(File, 0, "the individual ~w of scene object '~w' is not a kpmp:~w, its role in the scene",
                  [Iri, Name, Role])
    ),
    forall(( role_conflict(Role, Other), kpmp(Other, OC), rdfs_individual_of(Iri, OC) ),
           fail_with(File, 0, "the individual ~w of scene object '~w' is a kpmp:~w, but the scene makes it a ~w",
                     [Iri, Name, Other, Role])).

%   The rules compute K_m from the individuals' shape and pose, the physics simulates the scene's:
%   the two must describe the same object, or the manipulation regions and the target region's
%   members belong to another geometry and the plan is silently wrong. Values the file gives must
%   agree with the scene's within a millimetre (sizes), a centimetre (position), 0.05 rad
%   (orientation), 1 % or a gram (mass, of movable objects) and 0.01 (friction); values it leaves
%   out are the rules' business.
check_geometry('', _, _, _) :- !.
check_geometry(File, SceneFile, ObjectFacts, Pairs) :-
    forall(( member(F, ObjectFacts), arg(1, F, Name), arg(4, F, Shape), arg(5, F, Pose), arg(8, F, SLine),
             memberchk(Name-Iri-_, Pairs) ),
           ( arg(6, F, Mass), arg(7, F, Friction),
             (   Mass > 0.0
             ->  MassTolerance is max(0.001, 0.01 * Mass),
                 check_value(File, SceneFile, SLine, Name, Iri, hasMass, Mass, MassTolerance)
             ;   region_value(Iri, hasMass, FixedMass, MassLine), FixedMass < 0
             ->  fail_with(File, MassLine, "kpmp:hasMass of the fixed scene object '~w' is ~w; a mass is >= 0 (kg; a fixed object's is not used)",
                           [Name, FixedMass])
             ;   true   % a fixed object: the scene gives it no mass
             ),
             check_value(File, SceneFile, SLine, Name, Iri, hasFriction, Friction, 0.01),
             check_shape_type(File, SceneFile, SLine, Name, Iri, Shape),
             shape_values(Shape, Sizes),
             forall(member(P-V, Sizes), check_value(File, SceneFile, SLine, Name, Iri, P, V, 0.001)),
             Pose = pose(X, Y, Z, QX, QY, QZ, QW),
             forall(member(P-V, [hasPositionX-X, hasPositionY-Y, hasPositionZ-Z]),
                    check_value(File, SceneFile, SLine, Name, Iri, P, V, 0.01)),
             check_orientation(File, SceneFile, SLine, Name, Iri, [QX, QY, QZ, QW]) )).

%   A manipulation region the file asserts is a box in the object's frame where the robot may
%   touch it. On a fixed object or the target it contradicts the validity rules (the rules used
%   to drop it without a word); with a negative half extent it is no box (the error blamed the
%   rules file); and one that does not come within 5 cm of the object's shape is a typo (a 5 m
%   centre was accepted).
check_asserted_regions('', _, _) :- !.
check_asserted_regions(File, ObjectFacts, Pairs) :-
    kpmp(hasManipulationRegion, HR),
    forall(( member(F, ObjectFacts), arg(1, F, Name), arg(2, F, Role), arg(4, F, Shape),
             memberchk(Name-Iri-_, Pairs), rdf_line(Iri, HR, R, Line) ),
           check_asserted_region(File, Name, Role, Shape, R, Line)).

check_asserted_region(File, Name, Role, _, R, Line) :-
    Role \== 'ManipulatableObject', !,
    short_iri(R, SR),
    fail_with(File, Line, "scene object '~w' is a ~w but has the manipulation region ~w; the robot may touch only manipulatable objects other than the target",
              [Name, Role, SR]).
check_asserted_region(File, Name, _, Shape, R, _) :-
    short_iri(R, SR),
    Axes = [x-hasCentreX-hasHalfExtentX, y-hasCentreY-hasHalfExtentY, z-hasCentreZ-hasHalfExtentZ],
    shape_half_extents(Shape, Half),
    forall(( nth1(I, Axes, Axis-CP-HP), nth1(I, Half, OH) ),
           (   region_value(R, CP, C, LC), region_value(R, HP, H, LH)
           ->  (   H < 0
               ->  fail_with(File, LH, "kpmp:~w of the manipulation region ~w of scene object '~w' is ~w; a half extent is >= 0 (m)",
                             [HP, SR, Name, H])
               ;   Gap is abs(C) - H, Gap > OH + 0.05
               ->  fail_with(File, LC, "the manipulation region ~w of scene object '~w' begins ~3f m from the object's centre along its ~w axis, beyond its ~3f m half size plus 5 cm (regions are in the object's frame, m)",
                             [SR, Name, Gap, Axis, OH])
               ;   true
               )
           ;   true   % a value left out: the rules report it
           )),
    % A region below 1 mm along every axis is a point no push can hit: the object would be
    % silently untouchable.
    (   region_value(R, hasHalfExtentX, HX, LX), region_value(R, hasHalfExtentY, HY, _),
        region_value(R, hasHalfExtentZ, HZ, _), max_list([HX, HY, HZ], Max), Max < 0.001
    ->  fail_with(File, LX, "the manipulation region ~w of scene object '~w' has half extents (~w, ~w, ~w) m, below 1 mm along every axis: a point no push can hit",
                  [SR, Name, HX, HY, HZ])
    ;   true
    ).

region_value(R, Local, Value, Line) :-
    kpmp(Local, P),
    rdf_line(R, P, literal(L), Line), !,
    literal_text(literal(L), Text),
    atom_number(Text, Value).

shape_half_extents(box(SX, SY, SZ), [HX, HY, HZ]) :- HX is SX / 2, HY is SY / 2, HZ is SZ / 2.
shape_half_extents(cylinder(R, L), [R, R, HL]) :- HL is L / 2.
shape_half_extents(capsule(R, L), [R, R, HL]) :- HL is L / 2 + R.
shape_half_extents(sphere(R), [R, R, R]).

scene_ref(SceneFile, SLine, Ref) :-
    (   SceneFile \== '', SLine > 0
    ->  format(atom(Ref), " (~w:~w)", [SceneFile, SLine])
    ;   SceneFile \== '' -> format(atom(Ref), " (~w)", [SceneFile])
    ;   Ref = ''
    ).

shape_values(box(SX, SY, SZ), [hasSizeX-SX, hasSizeY-SY, hasSizeZ-SZ]).
shape_values(cylinder(R, L), [hasRadius-R, hasLength-L]).
shape_values(capsule(R, L), [hasRadius-R, hasLength-L]).
shape_values(sphere(R), [hasRadius-R]).

check_shape_type(File, SceneFile, SLine, Name, Iri, Shape) :-
    functor(Shape, Want, _),
    kpmp(hasShapeType, P),
    (   rdf_line(Iri, P, literal(L), Line),
        literal_text(literal(L), Text),
        \+ atom_string(Want, Text)
    ->  scene_ref(SceneFile, SLine, Ref),
        fail_with(File, Line, "kpmp:hasShapeType of ~w is \"~w\", but scene object '~w'~w is a ~w",
                  [Iri, Text, Name, Ref, Want])
    ;   true
    ).

check_value(File, SceneFile, SLine, Name, Iri, Prop, Want, Tolerance) :-
    scene_ref(SceneFile, SLine, Ref),
    format(atom(What), "scene object '~w'~w", [Name, Ref]),
    check_value(File, What, Iri, Prop, Want, Tolerance).

%   What names the scene's side, e.g. "scene object 'can1' (scene.yaml:12)".
check_value(File, What, Iri, Prop, Want, Tolerance) :-
    kpmp(Prop, P),
    forall(( rdf_line(Iri, P, literal(L), Line),
             literal_text(literal(L), Text),
             atom_number(Text, Got),
             abs(Got - Want) > Tolerance ),
           fail_with(File, Line, "kpmp:~w of ~w is ~w, but ~w has ~w (they must agree within ~w)",
                     [Prop, Iri, Got, What, Want, Tolerance])).

check_orientation(File, SceneFile, SLine, Name, Iri, Want) :-
    Props = [hasOrientationX, hasOrientationY, hasOrientationZ, hasOrientationW],
    (   maplist(orientation_literal(Iri), Props, Got, Lines)
    ->  foldl([A, B, S0, S]>>(S is S0 + A * B), Got, Want, 0.0, Dot),
        foldl([A, S0, S]>>(S is S0 + A * A), Got, 0.0, N2),
        (   N2 > 0.0,
            Angle is 2 * acos(min(1.0, abs(Dot) / sqrt(N2))),
            Angle =< 0.05
        ->  true
        ;   Lines = [Line | _],
            format(string(W), "~w", [Want]), format(string(G), "~w", [Got]),
            scene_ref(SceneFile, SLine, Ref),
            fail_with(File, Line, "the orientation (x, y, z, w) ~w of ~w is not scene object '~w''s ~w~w within 0.05 rad",
                      [G, Iri, Name, W, Ref])
        )
    ;   true
    ).

orientation_literal(Iri, Prop, Value, Line) :-
    kpmp(Prop, P),
    rdf_line(Iri, P, literal(L), Line), !,
    literal_text(literal(L), Text),
    atom_number(Text, Value).

role_conflict('FixedObject', 'ManipulatableObject').
role_conflict('ManipulatableObject', 'FixedObject').
role_conflict('ManipulatableObject', 'TargetObject').
role_conflict('TargetObject', 'FixedObject').

%   A class of the scene's objects.class may bring a role with it (an ontology's Bottle that is
%   also a FixedObject or a TargetObject): one that contradicts the object's role in the scene would
%   give a fixed object manipulation regions, or the scene a second target. The same test as an
%   individuals file's (check_role), at the object's line of the scene file.
check_scene_roles(SceneFile, ObjectFacts, Pairs) :-
    forall(( member(F, ObjectFacts), arg(1, F, Name), arg(2, F, Role), arg(8, F, Line),
             memberchk(Name-Iri-_, Pairs),
             role_conflict(Role, Other), kpmp(Other, OC), rdfs_individual_of(Iri, OC) ),
           fail_with(SceneFile, Line, "object '~w': its class makes it a kpmp:~w, but the scene makes it a ~w",
                     [Name, Other, Role])).

%   An object that is an instance of two classes the ontology declares disjoint (owl:disjointWith,
%   owl:AllDisjointClasses) is a contradiction: the rules would compute its regions from whichever
%   class they meet first.
check_disjoint(Source, Name-Iri-Line) :-
    forall(( disjoint_pair(A, B), rdfs_individual_of(Iri, A), rdfs_individual_of(Iri, B) ),
           (   short_iri(A, SA), short_iri(B, SB),
               fail_with(Source, Line, "object '~w' is a ~w and a ~w, classes the ontology declares disjoint",
                         [Name, SA, SB])
           )).

disjoint_pair(A, B) :-
    setof(X-Y, disjoint_declared(X, Y), Pairs),
    member(A-B, Pairs).

disjoint_declared(A, B) :-
    rdf(X, owl:disjointWith, Y),
    (   X @< Y -> A = X, B = Y ; A = Y, B = X ).
disjoint_declared(A, B) :-
    rdf(D, rdf:type, owl:'AllDisjointClasses'),
    rdf(D, owl:members, List),
    rdfs_list_to_prolog_list(List, Members),
    select(A, Members, Rest), member(B, Rest), A @< B.

%   Every class an object is asserted to be must be a class of the ontology, and a class given in
%   the scene file (objects[i].class) a shape class.
check_classes(Source, Ontology, FromScene, Name-Iri-Line) :-
    forall(rdf(Iri, rdf:type, C),
           (   declared_class(C) -> true
           ;   rdf_equal(C, owl:'NamedIndividual') -> true
           ;   rdf_equal(C, owl:'Thing') -> true
           ;   short_iri(C, Short),
               fail_with(Source, Line, "object '~w': class ~w is not a class of the ontology ~w",
                         [Name, Short, Ontology])
           )),
    (   FromScene == true -> check_shape_class(Source, Name, Iri, Line) ; true ),
    check_one_shape_class(Source, Name, Iri, Line).

%   object_class/2 answers one class: two shape classes neither of which specialises the other
%   (a Box that is also a Cylinder) leave the object's regions to whichever sorts first.
check_one_shape_class(Source, Name, Iri, Line) :-
    kpmp('ShapedObject', Shaped),
    findall(C, ( rdf(Iri, rdf:type, C), C \== Shaped, rdfs_subclass_of(C, Shaped) ), Cs0),
    sort(Cs0, Cs),
    forall(( select(C1, Cs, Rest), member(C2, Rest), C1 @< C2,
             \+ rdfs_subclass_of(C1, C2), \+ rdfs_subclass_of(C2, C1) ),
           (   short_iri(C1, S1), short_iri(C2, S2),
               (   rdf(Iri, rdf:type, C2, individuals:L2) -> At = L2 ; At = Line ),
               fail_with(Source, At,
                         "object '~w': classes ~w and ~w are two shape classes, neither a subclass of the other; an object has one shape class",
                         [Name, S1, S2])
           )).

check_shape_class(Source, Name, Iri, Line) :-
    forall(( rdf(Iri, rdf:type, C),
             \+ rdf_equal(C, kpmp:'FixedObject'),
             \+ rdf_equal(C, kpmp:'ManipulatableObject'),
             \+ rdf_equal(C, kpmp:'TargetObject') ),
           (   rdfs_subclass_of(C, kpmp:'ShapedObject'), \+ rdf_equal(C, kpmp:'ShapedObject')
           ->  true
           ;   short_iri(C, Short),
               fail_with(Source, Line,
                         "object '~w': class ~w is not a subclass of kpmp:ShapedObject",
                         [Name, Short])
           )).

check_target(Source, Name, Iri) :-
    (   rdfs_individual_of(Iri, kpmp:'TargetObject') -> true
    ;   fail_with(Source, 0, "the target '~w' (~w) is not a kpmp:TargetObject", [Name, Iri])
    ).

short_iri(Iri, Short) :-
    (   rdf_global_id(P:L, Iri) -> format(atom(Short), '~w:~w', [P, L]) ; Short = Iri ).


                 /*******************************************
                  *  Calling the rules                      *
                  *******************************************/

%   A property the rules need that an individual lacks is the fault of the file describing it:
%   the individuals file (at the individual's first statement), else the scene kpmp asserted it
%   from; the rules file only when neither describes the individual.
missing_property(Rules, Text, S, P) :-
    short_iri(S, SS), short_iri(P, PS),
    (   rdf(S, _, _, individuals:Line), nb_current(kpmp_individuals_file, File), File \== ''
    ->  fail_with(File, Line, "~w has no ~w, which the rules (~w, ~w) need", [SS, PS, Rules, Text])
    ;   rdf(S, _, _, scene), nb_current(kpmp_scene_file, Scene)
    ->  fail_with(Scene, 0, "~w has no ~w, which the rules (~w, ~w) need", [SS, PS, Rules, Text])
    ;   fail_with(Rules, 0, "~w raised: ~w has no ~w", [Text, SS, PS])
    ).

%   What a rules file could change for the rest of the process, unseen: the working directory
%   (kpmp resolves --out and later files against it) and user:message_hook/3 (which can silence
%   the errors of this rules file and of every later one).
process_state(state(Dir, Hooks)) :-
    working_directory(Dir, Dir),
    findall(R, catch(clause(user:message_hook(_, _, _), _, R), _, fail), Hooks).

require_process_state(Rules, state(Dir, Hooks)) :-
    working_directory(Now, Now),
    (   Now == Dir
    ->  true
    ;   working_directory(_, Dir),
        fail_with(Rules, 0, "the rules changed the working directory (to ~w); kpmp resolves its paths against it, so a rule must not", [Now])
    ),
    findall(R, catch(clause(user:message_hook(_, _, _), _, R), _, fail), Now1),
    (   Now1 == Hooks
    ->  true
    ;   forall(( member(R, Now1), \+ memberchk(R, Hooks) ), erase(R)),
        fail_with(Rules, 0, "the rules file defines user:message_hook/3, which hides errors (its own and those of later files); a rules file may not", [])
    ).

%!  rule_call(+Rules, +Module, +TimeLimit, +Goal) is det.
%   First solution of Module:Goal within TimeLimit seconds; failure, an exception or the time
%   limit throw kpmp_failed naming the rules file and the goal.
rule_call(Rules, Module, TimeLimit, Goal) :-
    goal_text(Goal, Text),
    % A rule's prints go to stderr, never into kpmp's stdout (which may be JSON).
    get_time(T0),
    catch(guarded(Rules, with_output_to(string(Out), call_with_time_limit(TimeLimit, once(Module:Goal)))),
          E, true),
    !,
    get_time(T1),
    (   var(E), Out \== "" -> format(user_error, "~w", [Out]) ; true ),
    (   var(E), T1 - T0 >= TimeLimit
    % A rule that caught the time-out went on past the limit and answered anyway.
    ->  fail_with(Rules, 0, "~w did not finish within ~w s (it went on after the time-out: a rule must not catch time_limit_exceeded)",
                  [Text, TimeLimit])
    ;   var(E) -> true
    ;   E == time_limit_exceeded
    ->  fail_with(Rules, 0, "~w did not finish within ~w s", [Text, TimeLimit])
    ;   E = kpmp_failed(_, _, _) -> throw(E)
    ;   E = error(kpmp_missing_property(S, P), _), atom(S), atom(P)
    ->  missing_property(Rules, Text, S, P)
    ;   message_line(E, Line), term_message(E, Msg),
        fail_with(Rules, Line, "~w raised: ~w", [Text, Msg])
    ).
rule_call(Rules, _, _, Goal) :-
    goal_text(Goal, Text),
    fail_with(Rules, 0, "~w failed", [Text]).

goal_text(Goal, Text) :-
    Goal =.. [Name|Args],
    maplist(arg_text, Args, Texts),
    atomic_list_concat(Texts, ', ', ArgText),
    format(string(Text), "~w(~w)", [Name, ArgText]).

arg_text(A, T) :- var(A), !, T = '_'.
arg_text(A, T) :- atom(A), short_iri(A, T), !.
arg_text(region(R, _), T) :- !, shallow(R, S), format(atom(T), 'region(~w, ...)', [S]).
arg_text(A, T) :- shallow(A, S), format(atom(T), '~q', [S]).

%   The target region is the space around the target: one that misses the target's centre left
%   the target without uncertainty and the planner without a goal it could plan for, silently.
check_target_in_region(Rules, TargetName, ObjectFacts, Region) :-
    Region = region(_, box(CX, CY, CZ, HX, HY, HZ)),
    (   memberchk(object(TargetName, _, _, _, pose(X, Y, Z, _, _, _, _), _, _, _), ObjectFacts),
        (   abs(X - CX) > HX + 1.0e-9 ; abs(Y - CY) > HY + 1.0e-9 ; abs(Z - CZ) > HZ + 1.0e-9 )
    ->  fail_with(Rules, 0,
                  "compute_target_region returned ~q, which does not contain the target's centre (~4f, ~4f, ~4f)",
                  [Region, X, Y, Z])
    ;   true
    ).

check_region(Rules, Pred, Region) :-
    (   Region = region(Rule, _), atom(Rule), \+ printable_name(Rule)
    ->  fail_with(Rules, 0,
                  "~w returned the rule name ~q: it must be 1-~w printable characters (it is printed in reports and plan files)",
                  [Pred, Rule, 200])
    ;   valid_region(Region) -> true
    ;   fail_with(Rules, 0,
                  "~w returned ~q, not region(Rule, box(CX, CY, CZ, HX, HY, HZ)) with finite numbers (m), |value| <= 1000, halves >= 0",
                  [Pred, Region])
    ).

valid_region(region(Rule, box(CX, CY, CZ, HX, HY, HZ))) :-
    atom(Rule),
    maplist(sane_length, [CX, CY, CZ, HX, HY, HZ]),
    maplist([H]>>(H >= 0), [HX, HY, HZ]).

%   Text a terminal shows as it is: no control characters (C0, DEL, C1).
printable_name(Atom) :-
    atom_length(Atom, N), N >= 1, N =< 200,
    atom_codes(Atom, Codes),
    forall(member(C, Codes), (C >= 0x20, C =\= 0x7f, \+ between(0x80, 0x9f, C))).

%   A finite number of metres no larger than a building: inf, nan and 1e308 are rule bugs.
sane_length(X) :-
    number(X),
    (   float(X) -> float_class(X, C), memberchk(C, [zero, subnormal, normal]) ; true ),
    abs(X) =< 1000.

in_region_names(Rules, Pairs, Iris, Names) :-
    maplist(iri_name(Rules, Pairs), Iris, Names0),
    exclude(==(''), Names0, Names).

%   A user's rule may report the table or the robot (individuals of the scene that are not
%   objects); only scene objects reach the planner. Anything else is a rule bug: a member that
%   is not an IRI, or an IRI that names nothing in the scene or the individuals file.
iri_name(Rules, _, Iri, _) :-
    var(Iri), !,
    % memberchk would bind it to the first object (the target), silently.
    fail_with(Rules, 0, "objects_in_target_region/2 returned a list with an unbound variable", []).
iri_name(_, Pairs, Iri, Name) :-
    memberchk(Name-Iri-_, Pairs), !.
iri_name(Rules, _, Iri, '') :-
    (   atom(Iri), rdf(Iri, rdf:type, _)
    ->  true
    ;   fail_with(Rules, 0, "objects_in_target_region/2 returned ~q, which is not an individual of the scene", [Iri])
    ).

object_knowledge(Rules, Module, TimeLimit, Name-Iri-_, object(Name, ClassName, Regions)) :-
    rule_call(Rules, Module, TimeLimit, object_class(Iri, Class)),
    (   atom(Class), declared_class(Class)
    ->  iri_local(Class, ClassName)
    ;   short_iri_or_term(Class, Shown),
        fail_with(Rules, 0, "object_class(~w, _) returned ~w, not a class of the ontology",
                  [Name, Shown])
    ),
    rule_call(Rules, Module, TimeLimit, compute_manipulation_regions(Iri, Regions)),
    (   is_list(Regions) -> true
    ;   fail_with(Rules, 0, "compute_manipulation_regions(~w, _) returned ~q, not a list",
                  [Name, Regions])
    ),
    forall(member(R, Regions), check_region(Rules, compute_manipulation_regions, R)),
    % The robot may never touch a fixed object or the target: a region there would be printed
    % and ignored (an individuals file asserting one is refused the same way).
    (   Regions \== [],
        (   rdfs_individual_of(Iri, kpmp:'TargetObject') -> Role = target
        ;   rdfs_individual_of(Iri, kpmp:'FixedObject') -> Role = fixed
        )
    ->  length(Regions, N),
        fail_with(Rules, 0, "compute_manipulation_regions(~w, _) returned ~d region(s) for a ~w object, which the robot may never touch; return []",
                  [Name, N, Role])
    ;   true
    ).

short_iri_or_term(T, S) :- atom(T), !, short_iri(T, S).
short_iri_or_term(T, S) :- shallow(T, T1), format(atom(S), '~q', [T1]).

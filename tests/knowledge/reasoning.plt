/*  plunit tests of configs/knowledge/reasoning.pl, the rules of Algorithm 1, over the shipped
    ontology and small hand-made scenes asserted here (no C++ involved).

    Run: swipl -g run_tests -t halt tests/knowledge/reasoning.plt
*/
:- use_module(library(plunit)).
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).

:- prolog_load_context(directory, Dir),
   atom_concat(Dir, '/../../configs/knowledge/', K),
   atom_concat(K, 'kpmp.owl', Owl),
   atom_concat(K, 'reasoning.pl', Rules),
   absolute_file_name(Owl, OwlAbs),
   absolute_file_name(Rules, RulesAbs),
   assertz(ontology_file(OwlAbs)),
   load_files(RulesAbs, []).

:- rdf_register_prefix(s, 'http://kpmp.org/scene#', [force(true)]).

                 /*******************************************
                  *  Scene building                         *
                  *******************************************/

iri(Name, Iri) :- rdf_global_id(s:Name, Iri).

value(S, P, V) :-
    rdf_global_id(kpmp:P, PI),
    (   number(V)
    ->  X is float(V), format(atom(A), '~w', [X]),
        rdf_assert(S, PI, literal(type('http://www.w3.org/2001/XMLSchema#double', A)))
    ;   rdf_assert(S, PI, literal(V))
    ).

type(S, Class) :-
    rdf_global_id(kpmp:Class, C),
    rdf_assert(S, rdf:type, C).

%   A fresh store: the ontology and a gripper with aperture 0.08 m and 0.075 m fingers.
fresh :-
    rdf_reset_db,
    ontology_file(Owl),
    rdf_load(Owl, [silent(true)]),
    iri(robot, R), iri(gripper, G),
    type(R, 'Robot'), type(G, 'Gripper'),
    rdf_global_id(kpmp:hasGripper, HG), rdf_assert(R, HG, G),
    value(G, hasAperture, 0.08),
    value(G, hasFingerLength, 0.075).

%   object(Name, RoleClass, Shape, Position[, Quaternion]): an upright object.
object(Name, Role, Shape, Pos) :- object(Name, Role, Shape, Pos, [0, 0, 0, 1]).
object(Name, Role, Shape, [X, Y, Z], [QX, QY, QZ, QW]) :-
    iri(Name, O),
    type(O, Role),
    value(O, hasName, Name),
    value(O, hasPositionX, X), value(O, hasPositionY, Y), value(O, hasPositionZ, Z),
    value(O, hasOrientationX, QX), value(O, hasOrientationY, QY),
    value(O, hasOrientationZ, QZ), value(O, hasOrientationW, QW),
    shape(Shape, O).

shape(box(SX, SY, SZ), O) :-
    value(O, hasShapeType, box),
    value(O, hasSizeX, SX), value(O, hasSizeY, SY), value(O, hasSizeZ, SZ).
shape(cylinder(R, L), O) :-
    value(O, hasShapeType, cylinder), value(O, hasRadius, R), value(O, hasLength, L).
shape(sphere(R), O) :-
    value(O, hasShapeType, sphere), value(O, hasRadius, R).

%   The paper's scenario: a target can, a low box next to it, a fixed wall, a far box.
scenario :-
    fresh,
    object(target, 'TargetObject', cylinder(0.025, 0.15), [0.80, 0.0, 0.475]),
    object(blocker, 'ManipulatableObject', box(0.06, 0.12, 0.10), [0.65, 0.0, 0.45]),
    object(wall, 'FixedObject', box(0.05, 0.30, 0.20), [0.80, 0.20, 0.50]),
    object(far, 'ManipulatableObject', box(0.08, 0.08, 0.06), [0.30, -0.45, 0.43]),
    object(bottle, 'ManipulatableObject', cylinder(0.03, 0.20), [0.75, -0.12, 0.50]).

class_local(O, Local) :-
    object_class(O, C),
    rdf_global_id(kpmp:Local, C).

approx(A, B) :- abs(A - B) < 1e-9.

                 /*******************************************
                  *  Tests                                  *
                  *******************************************/

:- begin_tests(target_region, [setup(scenario)]).

test(centred_on_target_with_gripper_sized_sides) :-
    iri(target, T),
    compute_target_region(T, region(Rule, box(X, Y, Z, HX, HY, HZ))),
    Rule == target_box_gripper_reach,
    approx(X, 0.80), approx(Y, 0.0), approx(Z, 0.475),
    approx(HX, 0.025 + 0.08 + 0.075),
    approx(HY, 0.025 + 0.08 + 0.075),
    approx(HZ, 0.075 + 0.075).

test(grows_with_the_gripper) :-
    iri(target, T),
    compute_target_region(T, region(_, box(_, _, _, H0, _, _))),
    iri(gripper, G),
    rdf_global_id(kpmp:hasAperture, P),
    rdf_retractall(G, P, _),
    value(G, hasAperture, 0.11),
    compute_target_region(T, region(_, box(_, _, _, H1, _, _))),
    rdf_retractall(G, P, _),
    value(G, hasAperture, 0.08),
    approx(H1 - H0, 0.03).

test(missing_gripper_data_throws, [error(kpmp_missing_property(_, _))]) :-
    iri(target, T),
    iri(gripper, G),
    rdf_global_id(kpmp:hasFingerLength, P),
    setup_call_cleanup(true,
                       ( rdf_retractall(G, P, _), compute_target_region(T, _) ),
                       value(G, hasFingerLength, 0.075)).

:- end_tests(target_region).

:- begin_tests(objects_in_target_region, [setup(scenario)]).

test(near_manipulatable_objects_and_target_only) :-
    iri(target, T),
    compute_target_region(T, R),
    objects_in_target_region(R, Os),
    maplist(iri, [target, blocker, bottle], Expected0),
    msort(Expected0, Expected),
    Os == Expected.

test(rotation_enlarges_the_footprint) :-
    % A 0.30 m long, 0.02 m thin board centred 0.20 m from the target in x misses the region
    % (half side 0.18 m) while its long side runs along y, and reaches into it turned 90 degrees
    % about z.
    iri(target, T),
    compute_target_region(T, R),
    object(board, 'ManipulatableObject', box(0.02, 0.30, 0.05), [1.00, 0.0, 0.425]),
    iri(board, P),
    objects_in_target_region(R, Os0),
    \+ memberchk(P, Os0),
    rdf_retractall(P, _, _),
    S is sqrt(0.5),
    object(board, 'ManipulatableObject', box(0.02, 0.30, 0.05), [1.00, 0.0, 0.425],
           [0, 0, S, S]),
    objects_in_target_region(R, Os1),
    memberchk(P, Os1),
    rdf_retractall(P, _, _).

:- end_tests(objects_in_target_region).

:- begin_tests(classification, [setup(scenario)]).

test(inferred_from_shape) :-
    maplist([N, C]>>(iri(N, O), class_local(O, C)), [target, blocker, bottle, far],
            Classes),
    Classes == ['TallThinObject', 'LowWideBox', 'TallThinObject', 'LowWideBox'].

test(compact_when_neither) :-
    object(ball, 'ManipulatableObject', sphere(0.04), [0.5, 0.3, 0.44]),
    object(cube, 'ManipulatableObject', box(0.05, 0.05, 0.06), [0.5, 0.4, 0.43]),
    iri(ball, B), iri(cube, C),
    class_local(B, 'CompactObject'),
    class_local(C, 'CompactObject').

test(asserted_class_wins) :-
    object(stack, 'ManipulatableObject', box(0.10, 0.10, 0.05), [0.4, 0.3, 0.425]),
    iri(stack, S),
    class_local(S, 'LowWideBox'),
    type(S, 'TallThinObject'),
    class_local(S, 'TallThinObject').

test(lying_cylinder_is_not_tall) :-
    % A 0.2 m can lying on its side (90 degrees about x): 0.06 m high, 0.2 m long.
    S is sqrt(0.5),
    object(lying, 'ManipulatableObject', cylinder(0.03, 0.20), [0.4, -0.3, 0.43], [S, 0, 0, S]),
    iri(lying, L),
    class_local(L, 'CompactObject').

:- end_tests(classification).

:- begin_tests(manipulation_regions, [setup(scenario)]).

test(fixed_objects_have_none) :-
    iri(wall, W),
    compute_manipulation_regions(W, []).

test(target_has_none) :-
    iri(target, T),
    compute_manipulation_regions(T, []).

test(tall_thin_below_com_on_the_side) :-
    iri(bottle, B),
    compute_manipulation_regions(B, Rs),
    Rs = [_|_],
    forall(member(region(Rule, box(_, _, CZ, HX, HY, HZ)), Rs),
           ( Rule == tall_thin_below_com,
             CZ + HZ =< 0.0,              % top at or below the centre of mass
             CZ - HZ =< -0.10,            % down to the bottom
             HX >= 0.03, HY >= 0.03 )).   % reaches the side surface

test(tall_thin_box_gets_four_side_slabs) :-
    object(post, 'ManipulatableObject', box(0.04, 0.04, 0.20), [0.3, 0.3, 0.5]),
    iri(post, P),
    compute_manipulation_regions(P, Rs),
    length(Rs, 4),
    forall(member(region(tall_thin_below_com, box(_, _, CZ, _, _, HZ)), Rs), CZ + HZ =< 0.0).

test(low_wide_box_side_faces_never_on_top) :-
    iri(blocker, B),
    compute_manipulation_regions(B, Rs),
    length(Rs, 4),
    forall(member(region(Rule, box(CX, CY, CZ, HX, HY, HZ)), Rs),
           ( Rule == low_wide_box_side_faces,
             CZ + HZ < 0.05,                                   % below the top face
             ( approx(abs(CX), 0.03) ; approx(abs(CY), 0.06) ),  % on a side face
             HX > 0, HY > 0 )),
    findall(CX, member(region(_, box(CX, _, _, _, _, _)), Rs), Xs),
    msort(Xs, [-0.03, 0.0, 0.0, 0.03]).

test(lying_cylinder_regions_follow_its_vertical_axis) :-
    % Lying along world y (90 degrees about x): the object's local y points up, so the regions
    % must stop below the top along local y and span the whole length along local z.
    S is sqrt(0.5),
    object(lying2, 'ManipulatableObject', cylinder(0.03, 0.20), [0.4, -0.3, 0.43], [S, 0, 0, S]),
    iri(lying2, L),
    compute_manipulation_regions(L, [region(compact_sides_below_top, box(_, CY, _, _, HY, HZ))]),
    CY + HY < 0.03,
    HZ >= 0.10.

test(asserted_constraint_replaces_computed_regions) :-
    iri(far, F),
    iri(far_region, R),
    type(R, 'ManipulationRegion'),
    rdf_global_id(kpmp:hasManipulationRegion, P),
    rdf_assert(F, P, R),
    forall(member(K-V, [hasCentreX-0.04, hasCentreY-0.0, hasCentreZ-0.0,
                        hasHalfExtentX-0.01, hasHalfExtentY-0.03, hasHalfExtentZ-0.02]),
           value(R, K, V)),
    compute_manipulation_regions(F, Rs),
    Rs == [region(asserted_manipulation_constraint, box(0.04, 0.0, 0.0, 0.01, 0.03, 0.02))].

test(class_without_rule_throws, [error(kpmp_rule_error(_))]) :-
    rdf_global_id(kpmp:'ShapedObject', Shaped),
    rdf_global_id(kpmp:'Weird', Weird),
    rdf_assert(Weird, rdf:type, owl:'Class'),
    rdf_assert(Weird, rdfs:subClassOf, Shaped),
    object(odd, 'ManipulatableObject', box(0.05, 0.05, 0.05), [0.2, 0.2, 0.425]),
    iri(odd, O),
    type(O, 'Weird'),
    compute_manipulation_regions(O, _).

:- end_tests(manipulation_regions).

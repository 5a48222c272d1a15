/*  kpmp reasoning process (paper Sec. 4.1, Algorithm 1), as Prolog rules over K_s.

    K_s is the ontology configs/knowledge/kpmp.owl plus the scene's individuals, held in
    SWI-Prolog's RDF store (library(semweb/rdf_db)); every fact is read through rdf/3 in the
    kpmp: namespace. kpmp consults this file afresh on every reasoning call, so editing it changes
    the next `kpmp knowledge` / `kpmp plan` without recompiling.

    The predicates kpmp calls (keep their names and argument shapes when you change the rules):

      compute_target_region(+Target, -TRgn)
      objects_in_target_region(+TRgn, -Objects)
      object_class(+Object, -Class)
      compute_manipulation_regions(+Object, -Regions)

    Target, Object, Class and the members of Objects are IRIs (atoms). A region is
        region(Rule, box(CX, CY, CZ, HX, HY, HZ))
    where Rule is the name of the rule that produced it (an atom kpmp prints and the planner
    logs), CX..CZ the box centre and HX..HZ its half extents (m), axis-aligned in the frame the
    region is expressed in: the WORLD frame for the target region, the OBJECT's frame (its
    shape's centre and axes) for manipulation regions, so they move with a pushed object.

    A rule that has no answer should throw error(kpmp_rule_error(Text), _) with a message for
    the user; kpmp reports it (and any other exception, and plain failure) as an error naming
    this file. A property a rule needs and an individual lacks is error(kpmp_missing_property(
    Individual, Property), _): kpmp names the file that describes the individual instead.
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(lists)).
:- use_module(library(apply)).

:- rdf_register_prefix(kpmp, 'http://kpmp.org/ontology/kpmp.owl#', [force(true)]).

:- multifile prolog:error_message//1.
prolog:error_message(kpmp_rule_error(Text)) --> [ '~w'-[Text] ].
prolog:error_message(kpmp_missing_property(S, P)) -->
    { (   rdf_global_id(Pre:Loc, P) -> true ; Pre:Loc = '':P ) },
    [ '~w has no ~w:~w'-[S, Pre, Loc] ].

%   Arguments declared r are IRIs written as prefix:local (e.g. kpmp:hasMass); rdf_meta expands
%   them when this file is loaded.
:- rdf_meta
    num(r, r, -),
    required_num(r, r, -),
    throw_missing(r, r).


                 /*******************************************
                  *  Parameters of the rules (SI units)     *
                  *******************************************/

%   An object is tall and thin when its height exceeds tall_thin_ratio times its largest
%   horizontal extent: pushed above its centre of mass it would tip over (a can is 2-3).
tall_thin_ratio(1.5).

%   Manipulation regions reach this far outside the object's surface (m), so a contact point
%   reported by the physics engine slightly off the surface (penetration, margins) still counts.
contact_margin(0.01).

%   Side-face regions stop this far below the top face (m): the gripper never pushes on top,
%   and a contact at the top edge would press the object down into the table.
top_clearance(0.01).


                 /*******************************************
                  *  Algorithm 1, line 2: the target region *
                  *******************************************/

%!  compute_target_region(+Target, -TRgn) is det.
%
%   A world-axis-aligned box centred on the target. Horizontally it reaches one gripper
%   aperture plus one finger length beyond the target's footprint: the space the opened gripper
%   needs to close around the target from any side, so any object inside it is in the way of the
%   grasp (or would be pushed into the target). Vertically it reaches one finger length above
%   and below the target's extent, the height band the fingers sweep.
compute_target_region(Target, region(target_box_gripper_reach, box(X, Y, Z, HX, HY, HZ))) :-
    world_position(Target, X, Y, Z),
    world_half_extents(Target, TX, TY, TZ),
    gripper(G),
    required_num(G, kpmp:hasAperture, Aperture),
    required_num(G, kpmp:hasFingerLength, FingerLength),
    Reach is Aperture + FingerLength,
    HX is TX + Reach,
    HY is TY + Reach,
    HZ is TZ + FingerLength.


                 /*******************************************
                  *  Algorithm 1, line 3: objects in TRgn   *
                  *******************************************/

%!  objects_in_target_region(+TRgn, -Objects) is det.
%
%   The manipulatable objects (the target included: TargetObject is a subclass of
%   ManipulatableObject) whose world bounding box overlaps TRgn, touching included. Only these
%   carry pose uncertainty in the planner. Fixed objects and the table never do.
objects_in_target_region(region(_, Box), Objects) :-
    findall(O, ( manipulatable(O), overlaps_world_box(O, Box) ), Found),
    sort(Found, Objects).

manipulatable(O) :-
    rdfs_individual_of(O, kpmp:'ManipulatableObject').

overlaps_world_box(O, box(X, Y, Z, HX, HY, HZ)) :-
    world_position(O, OX, OY, OZ),
    world_half_extents(O, OHX, OHY, OHZ),
    abs(OX - X) =< OHX + HX,
    abs(OY - Y) =< OHY + HY,
    abs(OZ - Z) =< OHZ + HZ.


                 /*******************************************
                  *  Classification                         *
                  *******************************************/

%!  object_class(+Object, -Class) is det.
%
%   The shape class of an object: the one asserted for it (any subclass of kpmp:ShapedObject,
%   including ones a user adds to the ontology), else the one inferred from its size by
%   inferred_class/2. The table and fixed objects are classified too (for the user's
%   information); their class never gives them regions.
object_class(O, Class) :-
    findall(C, asserted_shape_class(O, C), Cs),
    sort(Cs, Sorted),
    (   Sorted = [Class|_]
    ->  true
    ;   inferred_class(O, Class)
    ).

asserted_shape_class(O, C) :-
    rdf(O, rdf:type, C),
    \+ rdf_equal(C, kpmp:'ShapedObject'),
    rdfs_subclass_of(C, kpmp:'ShapedObject').

%   Height is measured along the object's vertical axis (the local axis closest to world z),
%   width is its largest horizontal extent.
inferred_class(O, Class) :-
    vertical_frame(O, _, _, Height, Width),
    tall_thin_ratio(K),
    (   Height > K * Width
    ->  rdf_equal(Class, kpmp:'TallThinObject')
    ;   shape_type(O, box), Height =< Width
    ->  rdf_equal(Class, kpmp:'LowWideBox')
    ;   rdf_equal(Class, kpmp:'CompactObject')
    ).


                 /*******************************************
                  *  Algorithm 1, line 4: manipulation regions
                  *******************************************/

%!  compute_manipulation_regions(+Object, -Regions) is det.
%
%   Where the gripper may touch Object, in the object's frame. The first matching clause wins:
%   fixed objects and the target are never touched; regions asserted in the individuals
%   (kpmp:hasManipulationRegion, a user's manipulation constraint) are used as given; otherwise
%   the object's shape class decides.
compute_manipulation_regions(O, []) :-
    rdfs_individual_of(O, kpmp:'FixedObject'), !.
compute_manipulation_regions(O, []) :-
    rdfs_individual_of(O, kpmp:'TargetObject'), !.
compute_manipulation_regions(O, Regions) :-
    findall(R, rdf(O, kpmp:hasManipulationRegion, R), Rs),
    Rs \== [], !,
    sort(Rs, Sorted),
    maplist(asserted_region, Sorted, Regions).
compute_manipulation_regions(O, Regions) :-
    object_class(O, Class),
    (   rdfs_subclass_of(Class, kpmp:'TallThinObject')
    ->  tall_thin_regions(O, Regions)
    ;   rdfs_subclass_of(Class, kpmp:'LowWideBox')
    ->  side_face_regions(O, low_wide_box_side_faces, Regions)
    ;   rdfs_subclass_of(Class, kpmp:'CompactObject')
    ->  side_face_regions(O, compact_sides_below_top, Regions)
    ;   rdf_global_id(Prefix:Local, Class),
        format(atom(Msg), 'no manipulation-region rule for class ~w:~w of ~w', [Prefix, Local, O]),
        throw(error(kpmp_rule_error(Msg), _))
    ).

asserted_region(R, region(asserted_manipulation_constraint, box(X, Y, Z, HX, HY, HZ))) :-
    required_num(R, kpmp:hasCentreX, X),
    required_num(R, kpmp:hasCentreY, Y),
    required_num(R, kpmp:hasCentreZ, Z),
    required_num(R, kpmp:hasHalfExtentX, HX),
    required_num(R, kpmp:hasHalfExtentY, HY),
    required_num(R, kpmp:hasHalfExtentZ, HZ).

%   Tall, thin objects: on their sides, from the bottom up to the centre of mass (the shape's
%   centre) and no higher, so a push cannot tip them over.
tall_thin_regions(O, Regions) :-
    contact_margin(M),
    vertical_frame(O, _, _, Height, _),
    Bottom is -Height / 2 - M,
    lateral_regions(O, tall_thin_below_com, Bottom, 0.0, Regions).

%   Low wide boxes and compact objects: on their sides along the whole height, never on top.
side_face_regions(O, Rule, Regions) :-
    contact_margin(M),
    top_clearance(C),
    vertical_frame(O, _, _, Height, _),
    Bottom is -Height / 2 - M,
    Top is Height / 2 - C,
    lateral_regions(O, Rule, Bottom, Top, Regions).

%   lateral_regions(+O, +Rule, +Low, +High, -Regions): regions on the sides of O between the
%   heights Low and High (m, along O's upward vertical axis, from its centre). A box gets one
%   thin slab per side face (the four faces whose normals are horizontal); a round shape one
%   box around its whole lateral surface, since its side is a single curved face.
lateral_regions(O, Rule, Low, High, Regions) :-
    contact_margin(M),
    half_extents(O, Halves),
    vertical_frame(O, V, Sign, _, _),
    MidV is Sign * (Low + High) / 2,
    HalfV is (High - Low) / 2,
    exclude(==(V), [0, 1, 2], [A, B]),
    nth0(A, Halves, HA),
    nth0(B, Halves, HB),
    (   shape_type(O, box)
    ->  findall(region(Rule, Box),
                ( member(Axis-Other-HAxis-HOther, [A-B-HA-HB, B-A-HB-HA]),
                  member(Side, [1, -1]),
                  Centre is Side * HAxis,
                  axis_box([V-MidV-HalfV, Axis-Centre-M, Other-0.0-HOther], Box)
                ),
                Regions)
    ;   HA1 is HA + M,
        HB1 is HB + M,
        axis_box([V-MidV-HalfV, A-0.0-HA1, B-0.0-HB1], Box),
        Regions = [region(Rule, Box)]
    ).

%   axis_box(+AxisSpecs, -Box): builds box/6 from Axis-Centre-Half triples given per axis index.
axis_box(Specs, box(CX, CY, CZ, HX, HY, HZ)) :-
    memberchk(0-CX-HX, Specs),
    memberchk(1-CY-HY, Specs),
    memberchk(2-CZ-HZ, Specs).


                 /*******************************************
                  *  Geometry of the individuals            *
                  *******************************************/

gripper(G) :-
    (   rdfs_individual_of(R, kpmp:'Robot'), rdf(R, kpmp:hasGripper, G)
    ->  true
    ;   throw(error(kpmp_rule_error('K_s has no kpmp:Robot with a kpmp:hasGripper'), _))
    ).

world_position(O, X, Y, Z) :-
    required_num(O, kpmp:hasPositionX, X),
    required_num(O, kpmp:hasPositionY, Y),
    required_num(O, kpmp:hasPositionZ, Z).

%   Unit quaternion (x, y, z, w); identity when the individual gives no orientation.
orientation(O, QX, QY, QZ, QW) :-
    (   num(O, kpmp:hasOrientationW, QW)
    ->  required_num(O, kpmp:hasOrientationX, QX),
        required_num(O, kpmp:hasOrientationY, QY),
        required_num(O, kpmp:hasOrientationZ, QZ)
    ;   QX = 0.0, QY = 0.0, QZ = 0.0, QW = 1.0
    ).

%   Rotation matrix rows of O's orientation.
rotation(O, [[R00, R01, R02], [R10, R11, R12], [R20, R21, R22]]) :-
    orientation(O, X, Y, Z, W),
    R00 is 1 - 2*(Y*Y + Z*Z), R01 is 2*(X*Y - Z*W),     R02 is 2*(X*Z + Y*W),
    R10 is 2*(X*Y + Z*W),     R11 is 1 - 2*(X*X + Z*Z), R12 is 2*(Y*Z - X*W),
    R20 is 2*(X*Z - Y*W),     R21 is 2*(Y*Z + X*W),     R22 is 1 - 2*(X*X + Y*Y).

shape_type(O, Type) :-
    (   rdf(O, kpmp:hasShapeType, Lit), literal_text(Lit, Text)
    ->  atom_string(Type0, Text), Type = Type0
    ;   throw_missing(O, kpmp:hasShapeType)
    ).

%!  half_extents(+O, -Halves) is det.
%   Half extents [HX, HY, HZ] (m) of O's bounding box in its own frame.
half_extents(O, Halves) :-
    shape_type(O, Type),
    (   Type == box
    ->  required_num(O, kpmp:hasSizeX, SX),
        required_num(O, kpmp:hasSizeY, SY),
        required_num(O, kpmp:hasSizeZ, SZ),
        maplist([S, H]>>(H is S / 2), [SX, SY, SZ], Halves)
    ;   Type == cylinder
    ->  required_num(O, kpmp:hasRadius, R),
        required_num(O, kpmp:hasLength, L),
        HL is L / 2,
        Halves = [R, R, HL]
    ;   Type == capsule
    ->  required_num(O, kpmp:hasRadius, R),
        required_num(O, kpmp:hasLength, L),
        HL is L / 2 + R,
        Halves = [R, R, HL]
    ;   Type == sphere
    ->  required_num(O, kpmp:hasRadius, R),
        Halves = [R, R, R]
    ;   format(atom(Msg), 'unknown kpmp:hasShapeType "~w" of ~w', [Type, O]),
        throw(error(kpmp_rule_error(Msg), _))
    ).

%   Half extents of the world-axis-aligned box bounding O: h_i = sum_j |R_ij| h_j.
world_half_extents(O, WX, WY, WZ) :-
    half_extents(O, H),
    rotation(O, Rows),
    maplist(abs_dot(H), Rows, [WX, WY, WZ]).

abs_dot(H, Row, W) :-
    foldl(add_abs_product, Row, H, 0.0, W).

add_abs_product(R, H, W0, W) :-
    W is W0 + abs(R) * H.

%!  vertical_frame(+O, -Axis, -Sign, -Height, -Width) is det.
%   Axis (0, 1, 2) is the local axis of O closest to world z and Sign (1 or -1) whether it points
%   up; Height is O's extent along it, Width its largest extent across it (m).
vertical_frame(O, Axis, Sign, Height, Width) :-
    rotation(O, [_, _, Row2]),
    findall(A-C, nth0(A, Row2, C), Pairs),
    foldl([A-C, B0-C0, B-Cb]>>( abs(C) > abs(C0) -> B-Cb = A-C ; B-Cb = B0-C0 ),
          Pairs, 2-0.0, Axis-Cz),
    ( Cz >= 0 -> Sign = 1 ; Sign = -1 ),
    half_extents(O, Halves),
    nth0(Axis, Halves, HV),
    Height is 2 * HV,
    exclude(==(Axis), [0, 1, 2], Across),
    findall(Hh, ( member(I, Across), nth0(I, Halves, Hh) ), Hs),
    max_list(Hs, HMax),
    Width is 2 * HMax.


                 /*******************************************
                  *  Reading literals                       *
                  *******************************************/

%   num(+S, +P, -Value): the numeric value of the literal S P has (typed or plain).
num(S, P, V) :-
    rdf(S, P, Lit),
    literal_text(Lit, Text),
    (   number(Text) -> V = Text
    ;   atom_number(Text, V0) -> V = V0
    ;   format(atom(Msg), 'value "~w" of ~w on ~w is not a number', [Text, P, S]),
        throw(error(kpmp_rule_error(Msg), _))
    ), !.

required_num(S, P, V) :-
    (   num(S, P, V0) -> V = V0 ; throw_missing(S, P) ).

%   kpmp names the file that describes S (the individuals file, or the scene) for this error.
throw_missing(S, P) :-
    throw(error(kpmp_missing_property(S, P), _)).

literal_text(literal(type(_, T)), T) :- !.
literal_text(literal(lang(_, T)), T) :- !.
literal_text(literal(T), T).

import os, re
# Regenerates the bad-input corpus and EXPECTED.tsv (python3 generate.py, from any folder).
OUT = os.path.dirname(os.path.abspath(__file__))
os.makedirs(OUT, exist_ok=True)
SCENE = """name: bad_example
robot:
  urdf: ../../../configs/robots/kuka_lwr_gripper.urdf
  base_pose: {xyz: [0, 0, 0.4]}
  end_effector: gripper_tcp
  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]
  gripper_opening: 0.08
  friction: 0.8
table:
  size: [1.0, 1.2, 0.04]
  pose: {xyz: [0.65, 0, 0.38]}
  friction: 0.5
objects:
  - name: target
    role: target
    shape: {type: cylinder, radius: 0.025, length: 0.15}
    pose: {xyz: [0.72, 0.0, 0.475]}
    mass: 0.2
    friction: 0.6
  - name: blocker
    role: manipulatable
    shape: {type: box, size: [0.06, 0.12, 0.10]}
    pose: {xyz: [0.57, 0.0, 0.45]}
    mass: 0.3
    friction: 0.5
  - name: wall
    role: fixed
    shape: {type: box, size: [0.12, 0.04, 0.20]}
    pose: {xyz: [0.72, 0.11, 0.50]}
uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}
""".splitlines()
RUN = """scene: ../../../configs/scenes/scenario1.yaml
engine: ode
physics: {time_step: 0.005}
knowledge: {ontology: ../../../configs/knowledge/kpmp.owl, rules: ../../../configs/knowledge/reasoning.pl}
planner:
  type: krrt
  max_time: 60
  bias: 0.3
  robustness_threshold: 0.6
  confidence_samples: 10
  control_samples: 10
  control_duration: [5, 40]
  seed: 1
  threads: 2
""".splitlines()

def idx(lines, prefix, nth=0):
    hits = [i for i, l in enumerate(lines) if l.strip().startswith(prefix)]
    return hits[nth]

cases = []  # (file, description, lines, expected 0-based index into lines, key substring)
def case(name, desc, base, edits, key, expect_at=None):
    lines = list(base)
    marked = None
    for (prefix, nth, new) in edits:
        i = idx(lines, prefix, nth)
        if new is None:
            del lines[i]
            marked = i
        elif isinstance(new, list):
            lines[i:i+1] = new
            marked = i
        else:
            lines[i] = new
            marked = i
    if expect_at is not None:
        marked = expect_at(lines) if callable(expect_at) else expect_at
    cases.append((name, desc, lines, marked, key))

S, R = SCENE, RUN
case('unknown_key_typo.yaml', "a typo in a key: 'frction' (did you mean 'friction'?)", S,
     [('friction: 0.5', 1, '    frction: 0.5')], 'objects[1].frction')
case('unknown_top_level_key.yaml', "an unknown top-level key 'objets' next to 'objects'", S,
     [('uncertainty:', 0, ['uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}', 'objets: []'])],
     'objets', expect_at=lambda L: idx(L, 'objets:'))
case('negative_friction.yaml', 'a negative friction coefficient', S,
     [('friction: 0.5', 1, '    friction: -0.2')], 'objects[1].friction')
case('two_targets.yaml', 'two objects with role target', S,
     [('role: manipulatable', 0, '    role: target')], 'objects[1].role')
case('no_target.yaml', 'no object with role target', S,
     [('role: target', 0, '    role: manipulatable')], 'objects', expect_at=lambda L: idx(L, 'objects:'))
case('duplicate_names.yaml', 'two objects named target', S,
     [('- name: blocker', 0, '  - name: target')], 'objects[1].name')
case('zero_mass.yaml', 'a manipulatable object with zero mass', S,
     [('mass: 0.3', 0, '    mass: 0')], 'objects[1].mass')
case('negative_size.yaml', 'a box with a negative side length', S,
     [('shape: {type: box, size: [0.06', 0, '    shape: {type: box, size: [0.06, -0.12, 0.10]}')],
     'objects[1].shape.size[1]')
case('zero_radius.yaml', 'a cylinder of radius 0', S,
     [('shape: {type: cylinder', 0, '    shape: {type: cylinder, radius: 0, length: 0.15}')],
     'objects[0].shape.radius')
case('target_too_wide.yaml', 'a target wider than the fully open gripper', S,
     [('shape: {type: cylinder', 0, '    shape: {type: cylinder, radius: 0.06, length: 0.15}')],
     'objects[0].shape')
case('empty_value.yaml', 'robot.base_pose given with no value', S,
     [('base_pose:', 0, '  base_pose:')], 'robot.base_pose')
case('wrong_type_mass.yaml', 'a mass that is a word, not a number', S,
     [('mass: 0.3', 0, '    mass: heavy')], 'objects[1].mass')
case('quoted_number.yaml', 'a mass given as a quoted string', S,
     [('mass: 0.3', 0, '    mass: "0.3"')], 'objects[1].mass')
case('tagged_number.yaml', 'a mass tagged as a string (!!str 0.3)', S,
     [('mass: 0.3', 0, '    mass: !!str 0.3')], 'objects[1].mass')
case('wrong_type_table.yaml', 'the table given as a list instead of a mapping', S,
     [('table:', 0, 'table: [1.0, 1.2, 0.04]'), ('size: [1.0, 1.2', 0, None), ('pose: {xyz: [0.65', 0, None),
      ('friction: 0.5', 0, None)], 'table', expect_at=lambda L: idx(L, 'table:'))
case('nan_value.yaml', 'a NaN coordinate', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, .nan, 0.45]}')], 'objects[1].pose.xyz[1]')
case('tiny_mass.yaml', 'a blocker of 1e-9 kg (ODE aborts on it)', S,
     [('mass: 0.3', 0, '    mass: 1.0e-9')], 'objects[1].mass')
case('on_table_edge.yaml', 'a blocker whose centre is 1 um inside the table edge (it tips off at once)', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, 0.599999, 0.45]}')], 'objects[1].pose')
case('huge_sigma.yaml', 'a position sigma of 1000 m', S,
     [('uncertainty:', 0, 'uncertainty: {position_sigma: 1000, yaw_sigma: 0.05}')], 'uncertainty.position_sigma')
case('wafer_table.yaml', 'a table 1e-20 m thick (ODE aborted on it)', S,
     [('size: [1.0, 1.2', 0, '  size: [1.0, 1.2, 1.0e-20]'), ('pose: {xyz: [0.65', 0, '  pose: {xyz: [0.65, 0, 0.4]}')],
     'table.size', expect_at=lambda L: idx(L, 'size: [1.0, 1.2'))
case('far_away_object.yaml', 'a fixed wall 1e5 m from the origin', S,
     [('pose: {xyz: [0.72, 0.11', 0, '    pose: {xyz: [100000.72, 0.11, 0.50]}')], 'objects[2].pose')
case('empty_class.yaml', "an object's class given as ''", S,
     [('role: manipulatable', 0, ['    role: manipulatable', "    class: ''"])], 'objects[1].class',
     expect_at=lambda L: idx(L, 'class:'))
case('hex_float.yaml', 'a mass written as a hex float (0x1p-2), which YAML has not', S,
     [('mass: 0.3', 0, '    mass: 0x1p-2')], 'objects[1].mass')
case('underflowing_number.yaml', 'a friction of 1e-5000 (below a double: it would read as 0)', S,
     [('friction: 0.5', 1, '    friction: 1e-5000')], 'objects[1].friction')
case('negative_fixed_mass.yaml', 'a fixed wall given a mass of -5 kg (not used, a slip all the same)', S,
     [('pose: {xyz: [0.72, 0.11', 0, ['    pose: {xyz: [0.72, 0.11, 0.50]}', '    mass: -5'])], 'objects[2].mass',
     expect_at=lambda L: idx(L, 'mass: -5'))
case('huge_mass.yaml', 'a blocker of 1e300 kg', S,
     [('mass: 0.3', 0, '    mass: 1.0e300')], 'objects[1].mass')
case('infinite_value.yaml', 'an infinite friction coefficient', S,
     [('friction: 0.6', 0, '    friction: .inf')], 'objects[0].friction')
case('joint_out_of_limits.yaml', 'initial joint 4 at 2.5 rad, beyond its 120 deg limit', S,
     [('initial_joints:', 0, '  initial_joints: [0.0, 0.1, 0.0, 2.5, 0.0, -0.6, 0.0]')],
     'robot.initial_joints[3]')
case('wrong_joint_count.yaml', 'six initial joint values for a 7-joint arm', S,
     [('initial_joints:', 0, '  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6]')], 'robot.initial_joints')
case('unknown_end_effector.yaml', "end-effector frame 'gripper_tpc' is not in the URDF", S,
     [('end_effector:', 0, '  end_effector: gripper_tpc')], 'robot.end_effector')
case('missing_urdf.yaml', 'the URDF file does not exist', S,
     [('urdf:', 0, '  urdf: ../robots/no_such_robot.urdf')], 'robot.urdf')
case('unparsable_urdf.yaml', 'the URDF file is not valid URDF (broken_robot.urdf beside it)', S,
     [('urdf:', 0, '  urdf: broken_robot.urdf')], 'robot.urdf')
case('gripper_too_wide.yaml', 'a gripper opening beyond the finger stroke', S,
     [('gripper_opening:', 0, '  gripper_opening: 0.2')], 'robot.gripper_opening')
case('floating_object.yaml', 'the blocker floats 5 cm above the table', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, 0.0, 0.50]}')], 'objects[1].pose')
case('sunk_object.yaml', 'the blocker is sunk 3 cm into the table', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, 0.0, 0.42]}')], 'objects[1].pose')
case('off_table.yaml', 'the blocker stands beyond the table edge', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [1.30, 0.0, 0.45]}')], 'objects[1].pose')
case('tilted_object.yaml', 'a box balanced on an edge', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, 0.0, 0.45], rpy: [0.3, 0, 0]}')], 'objects[1].pose')
case('interpenetrating.yaml', 'the blocker overlaps the target', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.69, 0.0, 0.45]}')], 'objects[1].pose')
case('robot_in_object.yaml', 'a fixed pillar through the gripper at the initial joints', S,
     [('uncertainty:', 0, ['  - name: pillar', '    role: fixed', '    shape: {type: box, size: [0.08, 0.08, 0.56]}',
                           '    pose: {xyz: [0.44, 0.0, 0.68]}', 'uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}'])],
     'robot.initial_joints', expect_at=lambda L: idx(L, 'initial_joints:'))
case('syntax_error.yaml', 'an unclosed flow sequence', S,
     [('size: [1.0, 1.2', 0, '  size: [1.0, 1.2, 0.04')], 'syntax error',
     # yaml-cpp notices the unclosed sequence where it gives up: the next line.
     expect_at=lambda L: idx(L, 'size: [1.0, 1.2') + 1)
case('missing_required_key.yaml', 'the blocker has no shape', S,
     [('shape: {type: box, size: [0.06', 0, None)], 'objects[1].shape',
     expect_at=lambda L: idx(L, '- name: blocker'))
case('duplicate_key.yaml', 'mass given twice in one object', S,
     [('friction: 0.5', 1, '    mass: 0.4')], 'objects[1].mass')
case('unknown_role.yaml', "role 'manipulable' (did you mean 'manipulatable'?)", S,
     [('role: manipulatable', 0, '    role: manipulable')], 'objects[1].role')
case('unknown_shape_type.yaml', "shape type 'cylindr'", S,
     [('shape: {type: cylinder', 0, '    shape: {type: cylindr, radius: 0.025, length: 0.15}')],
     'objects[0].shape.type')
case('negative_sigma.yaml', 'a negative position standard deviation', S,
     [('uncertainty:', 0, 'uncertainty: {position_sigma: -0.01, yaw_sigma: 0.05}')], 'uncertainty.position_sigma')
# run files
case('relative_path_missing.yaml', 'a run whose relative scene path does not exist', R,
     [('scene:', 0, 'scene: ../scenes/scenario1.yaml')], 'scene')
case('missing_knowledge_file.yaml', 'a run whose rules file does not exist', R,
     [('knowledge:', 0, ['knowledge:', '  ontology: ../../../configs/knowledge/kpmp.owl', '  rules: ../knowledge/no_rules.pl'])],
     'knowledge.rules', expect_at=lambda L: idx(L, 'rules:'))
case('bias_out_of_range.yaml', 'bias B = 1.5, outside [0, 1]', R, [('bias:', 0, '  bias: 1.5')], 'planner.bias')
case('threshold_out_of_range.yaml', 'R_threshold = -0.1, outside [0, 1]', R,
     [('robustness_threshold:', 0, '  robustness_threshold: -0.1')], 'planner.robustness_threshold')
case('reversed_duration.yaml', 'control duration [40, 5]', R,
     [('control_duration:', 0, '  control_duration: [40, 5]')], 'planner.control_duration')
case('endless_duration.yaml', 'controls of up to 2e6 steps (10000 s of motion each)', R,
     [('control_duration:', 0, '  control_duration: [1000000, 2000000]')], 'planner.control_duration')
case('huge_confidence_samples.yaml', 'two billion confidence samples', R,
     [('confidence_samples:', 0, '  confidence_samples: 2000000000')], 'planner.confidence_samples')
case('huge_validation_trials.yaml', 'two billion validation replays', R,
     [('seed:', 0, ['  validation_trials: 2000000000', '  seed: 1'])], 'planner.validation_trials',
     expect_at=lambda L: idx(L, 'validation_trials:'))
case('empty_duration.yaml', 'an empty control duration range', R,
     [('control_duration:', 0, '  control_duration: []')], 'planner.control_duration')
case('zero_samples.yaml', 'zero confidence samples', R,
     [('confidence_samples:', 0, '  confidence_samples: 0')], 'planner.confidence_samples')
case('zero_control_samples.yaml', 'zero control samples', R,
     [('control_samples:', 0, '  control_samples: 0')], 'planner.control_samples')
case('too_many_steered_controls.yaml', 'more steered controls than control samples (4 + 7 > 10)', R,
     [('seed:', 0, ['  steered_controls: 4', '  goal_steered_controls: 7', '  seed: 1'])],
     'planner.goal_steered_controls', expect_at=lambda L: idx(L, 'goal_steered_controls:'))
case('goal_bias_out_of_range.yaml', 'goal bias 2, outside [0, 1]', R,
     [('seed:', 0, ['  goal_bias: 2', '  seed: 1'])], 'planner.goal_bias',
     expect_at=lambda L: idx(L, 'goal_bias:'))
case('path_confidence_not_a_flag.yaml', 'path confidence 2, not 0 or 1', R,
     [('seed:', 0, ['  path_confidence: 2', '  seed: 1'])], 'planner.path_confidence',
     expect_at=lambda L: idx(L, 'path_confidence:'))
case('approach_clearance_not_a_flag.yaml', 'approach clearance 3, not 0 or 1', R,
     [('seed:', 0, ['  approach_clearance: 3', '  seed: 1'])], 'planner.approach_clearance',
     expect_at=lambda L: idx(L, 'approach_clearance:'))
case('push_pad_inset_not_a_flag.yaml', 'push pad inset 2, not 0 or 1', R,
     [('seed:', 0, ['  push_pad_inset: 2', '  seed: 1'])], 'planner.push_pad_inset',
     expect_at=lambda L: idx(L, 'push_pad_inset:'))
case('predicted_candidates_not_a_flag.yaml', 'predicted candidates -1, not 0 or 1', R,
     [('seed:', 0, ['  predicted_candidates: -1', '  seed: 1'])], 'planner.predicted_candidates',
     expect_at=lambda L: idx(L, 'predicted_candidates:'))
case('negative_coast_horizon.yaml', 'a coast horizon of -1 s', R,
     [('seed:', 0, ['  coast_horizon: -1', '  seed: 1'])], 'planner.coast_horizon',
     expect_at=lambda L: idx(L, 'coast_horizon:'))
case('zero_threads.yaml', 'zero worker threads', R, [('threads:', 0, '  threads: 0')], 'planner.threads')
case('nonpositive_time_step.yaml', 'a physics time step of 0', R,
     [('physics:', 0, 'physics: {time_step: 0}')], 'physics.time_step')
case('huge_motor_gain.yaml', 'a motor gain of 1e308 (it overflowed to NaN)', R,
     [('physics:', 0, 'physics: {time_step: 0.005, motor_gain: 1.0e308}')], 'physics.motor_gain')
case('nonpositive_max_time.yaml', 'a negative planning time budget', R,
     [('max_time:', 0, '  max_time: -5')], 'planner.max_time')
case('unknown_planner_type.yaml', "planner type 'krtt' (did you mean 'krrt'?)", R,
     [('type: krrt', 0, '  type: krtt')], 'planner.type')
case('unknown_engine.yaml', "engine 'odee' is not compiled in (did you mean 'ode'?)", R,
     [('engine:', 0, 'engine: odee')], 'engine')
case('two_documents.yaml', 'a second YAML document after ---, which would be ignored', S,
     [('uncertainty:', 0, ['uncertainty: {position_sigma: 0.01, yaw_sigma: 0.05}', '---', 'name: second'])],
     'YAML documents', expect_at=lambda L: idx(L, 'name: second'))
case('run_unknown_key.yaml', "a typo in a planner key: 'thread'", R,
     [('threads:', 0, '  thread: 2')], 'planner.thread')
case('huge_friction.yaml', 'a friction coefficient of 1e300 (a typo; it overflows the friction cone)', S,
     [('friction: 0.5', 1, '    friction: 1.0e300')], 'objects[1].friction')
case('object_not_a_mapping.yaml', 'an object entry that is a number, not a mapping (one error, not one per field)', S,
     [('- name: blocker', 0, ['  - 5', '  - name: blocker'])], 'objects[1]')
case('tab_indent.yaml', 'a line indented with a tab', S,
     [('friction: 0.5', 1, '\tfriction: 0.5')], 'indents with a tab')
case('negative_joint_margin.yaml', 'a negative joint limit margin', R,
     [('physics:', 0, ['physics: {time_step: 0.005}', 'validity: {joint_limit_margin: -0.02}'])],
     'validity.joint_limit_margin', expect_at=lambda L: idx(L, 'validity:'))
case('huge_self_clearance.yaml', 'a self-clearance of 0.5 m (centimetres were meant: the arm could not move)', R,
     [('physics:', 0, ['physics: {time_step: 0.005}', 'validity: {self_clearance: 0.5}'])],
     'validity.self_clearance', expect_at=lambda L: idx(L, 'validity:'))
case('huge_fall_height.yaml', 'a fall height of 1000 m: no object could ever fall', R,
     [('physics:', 0, ['physics: {time_step: 0.005}', 'validity: {fall_height: 1000}'])],
     'validity.fall_height', expect_at=lambda L: idx(L, 'validity:'))
case('huge_position_tolerance.yaml', 'a goal position tolerance of 10 m', R,
     [('physics:', 0, ['physics: {time_step: 0.005}', 'goal: {position_tolerance: 10}'])],
     'goal.position_tolerance', expect_at=lambda L: idx(L, 'goal:'))
case('huge_max_time.yaml', 'T_max = 1e300 s', R, [('max_time:', 0, '  max_time: 1e300')], 'planner.max_time')
case('huge_angle.yaml', 'a blocker turned by 1e300 rad', S,
     [('pose: {xyz: [0.57', 0, '    pose: {xyz: [0.57, 0.0, 0.45], rpy: [0, 0, 1e300]}')], 'objects[1].pose.rpy')

with open(os.path.join(OUT, 'EXPECTED.tsv'), 'w') as tsv:
    tsv.write('# file\tline\tkey substring (the diagnostic at that line must have a key containing it; '
              'for syntax errors the message)\n')
    for name, desc, lines, marked, key in cases:
        header = ['# Bad input for kpmp check: ' + desc + '.',
                  '# Expected: an error at line %d, key %s.' % (marked + 3, key)]
        text = '\n'.join(header + lines) + '\n'
        with open(os.path.join(OUT, name), 'w') as f:
            f.write(text)
        tsv.write('%s\t%d\t%s\n' % (name, marked + 3, key))
print(len(cases), 'cases')

// The reasoning process of the paper (Sec. 4.1, Alg. 1): from the semantic knowledge K_s (an OWL
// ontology plus the scene's robot and objects as its individuals) to the manipulation knowledge
// K_m the planner uses, computed by Prolog rules a user can edit without recompiling.
//
// Each call
//   1. loads the ontology (RDF/XML) into a fresh RDF store, and the individuals: asserted from
//      the scene (robot from its URDF model, table, objects with role, shape, pose, mass,
//      friction and optional class), or loaded from the OWL file KnowledgeConfig::individuals;
//   2. consults the rules file afresh, so an edited file takes effect on the next call;
//   3. calls compute_target_region/2, objects_in_target_region/2 and, per object,
//      object_class/2 and compute_manipulation_regions/2 (see configs/knowledge/reasoning.pl
//      for their contract and knowledge/README.md for how to change them).
//
// Frames: the target region is in the world frame; manipulation regions are in each object's
// frame (see knowledge/manipulation_knowledge.h).
//
// Threading: SWI-Prolog is embedded once per process and its RDF store is process-global, so
// calls are serialised by an internal mutex. Reason once, before planning, and share the
// resulting ManipulationKnowledge (plain, immutable data) with planner threads.
#pragma once

#include <cstddef>
#include <string>

#include "core/run_config.h"
#include "core/scene.h"
#include "knowledge/manipulation_knowledge.h"

namespace kpmp {

struct ReasonerOptions {
  /// s, wall-clock limit on each rule call; a rule still running then is an error (a rule that
  /// loops forever must not hang the planner).
  double ruleTimeLimit = 10.0;
  /// For command-line processes: if the whole call outlives its budget (ruleTimeLimit for each
  /// rule call and for loading the rules file, plus 5 s), print the error and end the process
  /// with exit code 2. Prolog code can escape the per-call limit (a blocking foreign call, a
  /// rule that catches the time-out, directives of a file the rules load, an XML entity bomb in
  /// an OWL file), and a command must never hang on bad input. A library caller that cannot
  /// afford to lose its process leaves it off and gets the per-call limit only.
  bool exitOnOverrun = false;
  /// Bytes the process may grow by (resident memory) while reasoning, where exitOnOverrun is
  /// set; past it the process ends the same way, naming the rules file. A rule that asserts
  /// without end, a directive that raises Prolog's stack limit, a gigantic atom built outside
  /// the stacks: each takes the machine's memory long before the time limit ends it. The growth
  /// counts from the start of the call, so the first call in a process includes starting
  /// SWI-Prolog: kpmp's own rules on the shipped scenes grow it by 4-8 MB in all. Resident
  /// memory is read from /proc/self/statm every 20 ms; without /proc there is no memory limit.
  /// 512 MB: SWI-Prolog itself aborts the process (a fatal "Could not allocate memory") when a
  /// term read from an endless file (a rules file that includes /dev/zero) needs a buffer of
  /// about 1 GB, so the limit must come first. Under an address-space limit (ulimit -v) the
  /// process also ends, the same way, once its virtual size reaches 90 % of it.
  std::size_t memoryLimit = std::size_t{512} << 20;
};

/// Runs the reasoning process for `scene` with the files of `config`.
///
/// Throws Error, each Diagnostic naming the file at fault (and Prolog's line and message where
/// Prolog gives one), when: a file is missing; the ontology or individuals file is not
/// well-formed RDF/XML or lacks a class the scene needs; an object's class is not a class of the
/// ontology (or, from the scene file, not a shape class); the rules file has a syntax error or
/// lacks one of the four predicates; a rule fails, throws, exceeds the time limit or returns a
/// malformed answer; the individuals file lacks an object of the scene. The scene must have a
/// robot model (for the gripper's aperture and finger size) and a target.
ManipulationKnowledge reason(const SceneDescription& scene, const KnowledgeConfig& config,
                             const ReasonerOptions& options = {});

/// The same for a loaded run file (run.scene with run.knowledge).
ManipulationKnowledge reason(const RunConfig& run, const ReasonerOptions& options = {});

/// Finger geometry the reasoner reads from a robot model: the gripper's finger links are the
/// child links of its prismatic finger joints, and their first collision box gives the sizes.
/// Zero where the model has no such finger.
struct GripperGeometry {
  double maxAperture = 0.0;      ///< m, opening with the finger joints at their upper limits
  double fingerLength = 0.0;     ///< m, largest extent of a finger's collision shape
  double fingerWidth = 0.0;      ///< m, middle extent
  double fingerThickness = 0.0;  ///< m, smallest extent
};
GripperGeometry gripperGeometry(const RobotModel& robot);

}  // namespace kpmp

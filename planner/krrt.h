// KRRT: the paper's knowledge-oriented physics-based kinodynamic RRT (Alg. 4, with Alg. 2-3) as
// an OMPL planner (ompl::base::Planner over a control SpaceInformation, as OMPL's control planners). Per iteration:
//  5: p_rand <- SampleRandomPose(K_m, B)           region-biased TCP pose (pose_sampler.h)
//  6: E_near <- nearest node by TCP pose distance  (OMPL GNAT over |dp| + w * angle; with
//     probability KrrtSettings::arrangementBias among one object arrangement's nodes only, or
//     among the arrangements that leave room for the hand, approach_clearance.h)
//  7: SearchControls: k random controls x random durations in [min, max] steps from E_near
//     (optionally one of them steered towards p_rand, see KrrtSettings::steeredControls),
//     each propagated with a validity check at every step (and stopped early on entering
//     R_goal); keep the valid one whose end TCP pose is nearest p_rand (R_goal wins). By
//     default (KrrtSettings::predictedCandidates) they are instead propagated in the order of
//     their kinematically predicted end pose until one is valid
//  8: ConfidenceIndex (Alg. 2): re-propagate that control from n states sampled from U_E_near;
//     c = valid / n (c = 1 without evaluation when U_E_near has no spread). With path
//     confidence (KrrtSettings::pathConfidence) the trials are instead the surviving trial
//     states carried from the root, and c = survivors / n is the whole path's
//  9: add E_new only if c > R_threshold (note: R = 0, the ablation, still needs c > 0, i.e. at
//     least one valid trial; R = 1 admits nothing when n trials can fail). Lazily by default
//     (KrrtSettings::lazyConfidence): E_new enters the tree unevaluated and lines 8-12 run when
//     line 6 first selects it (it leaves the tree if c <= R_threshold) or at once if it may be in
//     R_goal; the tree that grows, and the plan, are those of the eager order
// 12: U_E_new <- UpdateUncertaintyRegion (Alg. 3, Eqs. 2-3) over the valid trials
// 13: stop when the TCP of E_new is in R_goal for U_E_new's target uncertainty (path confidence:
//     and more than R_threshold of the n trials end graspable; plan validation: and the path
//     passes its replays).
// Random numbers: iteration i, candidate j and trial t each draw from their own stream seeded by
// (seed, i, j or t) (the root's carried trials by (seed, 0, t)), and candidates/trials run on the context's worker pool writing per-index
// results, so the tree is identical for any thread count.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include <ompl/control/planners/PlannerIncludes.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include "planner/approach_clearance.h"
#include "planner/context.h"
#include "planner/ompl_glue.h"
#include "planner/push_sampler.h"

namespace kpmp {

struct KrrtSettings {
  double bias = 0.3;                 ///< B
  double robustnessThreshold = 0.6;  ///< R_threshold
  int confidenceSamples = 10;        ///< n
  int controlSamples = 10;           ///< k
  int minSteps = 5, maxSteps = 40;   ///< control duration range (physics steps)
  std::uint64_t seed = 1;
  std::uint64_t maxIterations = 0;   ///< 0 = until the termination condition
  /// false: the baseline "KRRT without confidence index" (c is not evaluated, every valid
  /// control is added, uncertainty is not propagated).
  bool useConfidence = true;
  /// Of the k candidates, this many are steered instead of uniform (an extension of the paper's
  /// direct control sampling, which draws all k uniformly): the joint velocities that move the
  /// TCP towards p_rand over the candidate's duration by damped least squares on the Jacobian
  /// (forward kinematics only; the physics still decides the outcome), scaled into the limits.
  /// 0 = the paper's purely random sampling.
  int steeredControls = 1;
  /// Of the k candidates, this many (after the steered ones) are steered the same way towards
  /// the nearest pose of R_goal's centre (the target's centre, side grasp at the heading nearest
  /// the node's): a connection attempt, chosen only if it ends nearest p_rand or reaches R_goal.
  /// 0 = off (the paper).
  int goalSteeredControls = 1;
  /// Probability that p_rand is an R_goal centre pose (target centre, side grasp at a heading
  /// within +-90 deg of the base-to-target direction) instead of a sampler draw: RRT's goal bias,
  /// an extension of Alg. 4 (0 = the paper).
  double goalBias = 0.0;
  /// Probability that p_rand is a push pose beyond a manipulation region of a movable object of
  /// the target region (push_sampler.h) instead of a SampleRandomPose draw: an extension of
  /// Alg. 4 (0 = the paper). Applied after goalBias; B governs the remaining draws.
  double pushBias = 0.4;
  /// Probability that line 6 picks E_near among the nodes of one object arrangement instead of
  /// the whole tree: an arrangement is the displacement of every movable object from its start,
  /// in kArrangementCell cells in x and y; the arrangement is drawn uniformly among those the tree
  /// holds (in the order it reached them), then its node nearest p_rand is taken. Why: nearly
  /// every node of a tree leaves the objects where they were, so the nodes after a push that
  /// cleared the way are almost never nearest a sample near the target, and a problem needing
  /// two pushes (or a push and an approach) stalls. When the start arrangement leaves no room
  /// for the hand at R_goal (ApproachClearance, approach_clearance.h) and the tree holds
  /// arrangements that do, the draw is instead the nearest node among all of those ("open")
  /// arrangements: the search goes on where a push has cleared the way, not in one of the
  /// hundreds of arrangements that nudged a box by a centimetre. With an open start the test
  /// tells nothing apart and is not used. An extension of Alg. 4 (0 = the paper).
  double arrangementBias = 0.6;
  /// Whether the arrangement draw above uses the approach clearance (false: always uniform, as
  /// session 16's planner).
  bool approachClearance = true;
  /// Whether push samples draw their contact height the finger pads' half height
  /// (GoalRegion::fingerHalfHeight) inside the manipulation region, so the pads above and below
  /// the TCP touch the object within it, not just the TCP (PushPoseSampler). An extension (false:
  /// the TCP anywhere in the region, as before session 24).
  bool pushPadInset = false;
  static constexpr double kArrangementCell = 0.02;  ///< m
  /// Plan validation (an extension of Alg. 4 line 13): when E_new reaches R_goal, the path from
  /// the root is replayed open-loop from this many initial states sampled from U_E_init (as
  /// `kpmp execute` does) and accepted as the solution only if at least `validationSuccess` of
  /// the replays stay valid and end graspable; otherwise the node stays in the tree (out of
  /// nearest-neighbour selection) and the search goes on. Per-edge
  /// confidence compounds along a path (and the edges near the target share one true target
  /// pose); this bounds the whole plan's success instead. 0 = off (the paper).
  int validationTrials = 0;
  double validationSuccess = 0.5;
  /// Path confidence (an extension of Alg. 2-3): the root draws n trial states from U_E_init
  /// once, and every edge propagates the end states of the trials that survived the path so far
  /// (instead of n fresh draws from U_E_near), so c = survivors / n estimates the open-loop
  /// success of the whole root-to-node path, and a node in R_goal is a solution only if more
  /// than R_threshold of the n trials also end graspable. Alg. 3 still gives U_E (R_goal's
  /// target sigma). Why: per-edge trials redraw the target pose at every edge, so failures that
  /// share one true pose (edges near the target) compound in execution but not in c.
  /// false = the paper.
  bool pathConfidence = false;
  /// Evaluate lines 8-12 of Alg. 4 when a node is first selected as E_near instead of when it is
  /// made. Never-expanded nodes (about 40 % of a tree) then cost no trials, and the plan is the
  /// same: a node is only ever used as a parent, or as a solution, after it passed, so every
  /// selection, candidate and trial is the one the eager order makes (streams are keyed by the
  /// iteration that made the node). A node that may be in R_goal (its nominal state is in R_goal
  /// for its parent's target sigma, which Alg. 3 never lowers) is evaluated at once.
  /// Only the counters differ: rejections count evaluated nodes. false = the eager order.
  bool lazyConfidence = true;
  /// Line 7 in predicted order (an extension of the paper's direct control sampling, which
  /// propagates all k and keeps the valid one ending nearest p_rand): the k controls are ranked
  /// by forward kinematics of q + u t (R_goal-steered ones that pass through R_goal first, then
  /// by predicted end distance to p_rand) and propagated in that order (an ordered search,
  /// WorkerPool::parallelPrefix), until one is valid; that one is chosen. Most candidates that the paper's rule
  /// would keep are also the predicted nearest, and an iteration then propagates 1-2 controls
  /// instead of k (about 40 % fewer propagations per iteration on the shipped scenes). The
  /// choice may differ from the paper's when contact bends a motion away from its prediction.
  /// false = the paper's rule.
  bool predictedCandidates = true;
  /// Physics steps a chosen control's end state is coasted with the arm commanded to stop, when
  /// an object in it is still moving (planner.coast_horizon / time_step; 0 = off, the paper).
  /// The control is refused (coastRejected()) if on the way an object falls, touches the target
  /// or moves the target; the coast ends once every object is at rest. Why: a push that sets a
  /// ball rolling towards the table's edge passes every check up to the fall, and the subtree
  /// grown after it dies there (deadEnds()); a plan may also end with an object still sliding
  /// onto the target. Only the objects' rules are asked: the arm's own contacts while it brakes
  /// are the next edge's to judge.
  int coastSteps = 0;
  /// Settle the confidence trials of free motions in FreeMotionProbe::kSettleSteps steps
  /// (free_motion.h): an edge whose nominal propagation never touches a movable object nor comes
  /// near an uncertain one, from a state with every movable object at rest, moves the robot in
  /// every trial as in the nominal one, so a trial can fail only at its sampled start. The same
  /// streams and, but for draws the probe's bounds miss, the same c and U_E_new as simulating each
  /// trial to its end. Not for carried trials (path confidence). false = every trial to its end.
  bool settleFreeTrials = true;
};

class KRRT : public ompl::base::Planner {
 public:
  struct Node {
    omplglue::WorldStateSpace::StateType* state = nullptr;
    ompl::control::Control* control = nullptr;  ///< edge from parent (null at the root)
    Node* parent = nullptr;
    std::vector<double> u;      ///< rad/s
    int steps = 0;
    double confidence = 1.0;    ///< c of the edge (path confidence: of the whole path)
    UncertaintyRegion region;   ///< U_E of this node
    double goalDistance = 0.0;
    /// Path confidence only: end states of the root's trials that stayed valid up to here, and
    /// each trial's initial target pose (its target-moved reference, as in `kpmp execute`).
    std::vector<WorldState> particles;
    std::vector<Pose> particleTargets;
    /// Lazy confidence: lines 8-12 have not run yet, so confidence is 1 and region is the
    /// parent's until they do; `iteration` is the one that made the node (its trial streams).
    bool pending = false;
    bool rejected = false;  ///< failed its lazy evaluation: out of the tree (kept for ownership)
    /// Reached R_goal but failed plan validation or path confidence's graspable check: out of
    /// nearest-neighbour selection, and never the end of an approximate path.
    bool goalRejected = false;
    std::uint64_t iteration = 0;
    bool freeMotion = false;  ///< the edge from the parent is a free motion (free_motion.h)
    /// An expansion's k controls all failed within the shortest duration, one by an object's own
    /// rule: out of nearest-neighbour selection (deadEnds()).
    bool deadEnd = false;
    int arrangement = -1;     ///< index into arrangements_ (KrrtSettings::arrangementBias)
    std::size_t order = 0;    ///< creation order (the root is 0): breaks ties of nearest()
  };

  KRRT(const ompl::control::SpaceInformationPtr& si, PlanningContext& context, KrrtSettings settings);
  ~KRRT() override;

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Called from solve() about every progressInterval seconds, and once at the end.
  std::function<void(const Progress&)> progress;
  double progressInterval = 1.0;

  /// Root-to-goal nodes of the last solution (empty if none). Valid until clear().
  std::vector<const Node*> solutionNodes() const;
  /// Without a solution: root-to-node nodes of the approximate solution, the path to the
  /// evaluated node nearest R_goal (goal distance), the first such node on ties; empty if that
  /// is the root. With a solution: solutionNodes(). Valid until clear().
  std::vector<const Node*> approximateNodes() const;
  std::uint64_t iterations() const { return iterations_; }
  /// Nodes in the tree (the root, evaluated nodes and, with lazy confidence, nodes not yet
  /// evaluated); nodes that failed a lazy evaluation are not counted.
  std::uint64_t treeSize() const { return nodes_.size() - lazilyRejected_; }
  std::uint64_t rejectedByConfidence() const { return rejectedByConfidence_; }
  std::uint64_t noValidControl() const { return noValidControl_; }
  /// Goal-reaching paths rejected: plan validation, or (path confidence) too few trials graspable.
  std::uint64_t rejectedPlans() const { return rejectedPlans_; }
  double bestGoalDistance() const { return bestGoalDistance_; }
  /// Evaluated edges whose trials were settled as free motions (KrrtSettings::settleFreeTrials).
  std::uint64_t settledEdges() const { return settledEdges_; }
  /// Nodes taken out of selection because all k controls of an expansion failed within the
  /// shortest control duration, at least one by a rule an object breaks by its own motion (fell,
  /// onto the target, target moved, a blow-up): a state whose objects are already on their way
  /// to breaking a rule (a ball rolling off the table, a can tipping onto the target) whatever
  /// the arm does. Such a node can have no child, and the nearest-node and arrangement draws would pick it again and again (a node
  /// alone in its arrangement gets 1/#arrangements of those draws). The root is never taken out.
  /// An extension: the paper's Alg. 4 keeps every node.
  std::uint64_t deadEnds() const { return deadEnds_; }
  /// Chosen controls refused by KrrtSettings::coastSteps.
  std::uint64_t coastRejected() const { return coastRejected_; }
  /// Whether `end`'s objects, coasted with the arm stopped (KrrtSettings::coastSteps), come to
  /// rest without breaking an object's rule; true at once when none is moving.
  bool coastsClear(const WorldState& end);

  // Steps of Alg. 4, public for tests.
  /// SearchControls: returns the chosen candidate index or -1; fills `candidateStates_`.
  struct Candidate {
    std::vector<double> u;
    int steps = 0;
    ControlOutcome outcome;
    double distance = 0.0;  ///< TCP pose distance of the end state to p_rand
    /// Whether this iteration propagated it (with predicted candidates, those ranked after the
    /// first valid one are not, or were stopped as superseded on more than one thread: their
    /// outcome and distance are stale or Interrupted).
    bool propagated = false;
    bool free = false;  ///< a free motion for the near node's U_E (FreeMotionWatch)
    /// Its place in the predicted order (WorkerPool::superseded stops it once an earlier one is
    /// valid); -1 = not ranked.
    std::size_t rank = static_cast<std::size_t>(-1);
  };
  /// `maxTcpSpeed` (m/s) caps the speed of the p_rand-steered candidates (push samples), as
  /// steeredControl does.
  int searchControls(const Node& near, const Pose& pRand, std::uint64_t iteration,
                     double maxTcpSpeed = std::numeric_limits<double>::infinity());
  /// Whether at least settings_.validationSuccess of settings_.validationTrials open-loop
  /// replays of the root-to-`goal` path stay valid and end graspable (streams (seed, iteration,
  /// t)). The replays run in chunks of kValidationChunk and stop once the answer is certain, or
  /// (as a rejection) when `stop` says the planning time is up: 10000 replays had run 110 s past
  /// T_max.
  bool validatePlan(const Node& goal, std::uint64_t iteration, const std::function<bool()>& stop);
  static constexpr std::size_t kValidationChunk = 8;
  /// The R_goal centre pose (GoalRegion::centre) nearest a TCP pose: the side grasp with the
  /// same heading and finger order, its approach pitched by GoalRegion::approachPitch(), for a
  /// target with uncertainty `targetSigma`; if that centre is outside R_goal (a long target
  /// across the opening), the one at the nearest heading (0.01 rad steps) whose centre is in it.
  Pose nearestGoalPose(const Pose& tcp, const Pose& target, const Vec3& targetSigma) const;
  /// The steered control: joint velocities (within the limits) moving the TCP from its pose at
  /// `q` towards `goal` in `duration` s (damped least squares; the error is capped per call).
  /// `maxTcpSpeed` caps the speed of a point 10 cm from the TCP (translation plus lever-arm rotation).
  std::vector<double> steeredControl(const std::vector<double>& q, double finger, const Pose& goal,
                                     double duration,
                                     double maxTcpSpeed = std::numeric_limits<double>::infinity()) const;
  const std::vector<Candidate>& candidates() const { return candidates_; }
  const WorldState& candidateState(int j) const { return candidateStates_[static_cast<std::size_t>(j)]; }

  struct Confidence {
    double c = 0.0;
    std::vector<const WorldState*> nearTrials;  ///< valid trials' start states (carried: in near.particles)
    std::vector<const WorldState*> newTrials;   ///< their end states
    std::vector<std::size_t> valid;             ///< path confidence: indices into near.particles
  };
  /// ConfidenceIndex (Alg. 2) of holding `u` for `steps` from `near`: n fresh trials from
  /// U_E_near, or, when `near` carries particles (path confidence), one trial per particle with
  /// c = survivors / n.
  /// `trialSteps` (< steps) simulates each trial for that many steps only, and on to `steps` while
  /// an object still moves (settled free motions, free_motion.h). With `stopOnceRejected` the
  /// trials run in index order and stop once c > R_threshold is out of reach: the
  /// edge is rejected either way, and c is then the passed trials so far over n.
  /// (WorkerPool::parallelPrefix: a worker does not wait for the others between trials.)
  /// The interrupt of parallelPrefix item `item`'s propagation: T_max, or an earlier item that
  /// decided the search (then `superseded` is set: not an interrupt by T_max).
  Interrupt stopWhenSuperseded(std::size_t item, bool& superseded) const;
  /// Adds itemCounters_ to the context's counters: all of an item `counted` says the search
  /// used, only the time and ProfileCounters::supersededSteps of the others.
  void tallyItems(const std::function<bool(std::size_t)>& counted);
  Confidence confidenceIndex(const Node& near, const std::vector<double>& u, int steps,
                             std::uint64_t iteration, int trialSteps = -1, bool stopOnceRejected = false);
  /// Path confidence: the fraction of the n trials whose state at `node` is graspable.
  double graspableFraction(const Node& node) const;
  /// The node nearest `p` by TCP pose distance (evaluated or not).
  /// `arrangement` >= 0: among that arrangement's nodes only (KrrtSettings::arrangementBias);
  /// kOpenArrangements: among the nodes of every open arrangement.
  /// Null if there is none (an arrangement whose nodes all left selection).
  const Node* nearest(const Pose& p, int arrangement = -1) const;
  /// Line 6 with lazy confidence: the nearest node that has passed its confidence index,
  /// evaluating pending nodes on the way (those that fail leave the tree). Null only if none is
  /// left (in that arrangement, for `arrangement` >= 0).
  Node* selectNear(const Pose& p, int arrangement = -1);
  /// `arrangement` for nearest() / selectNear(): the nodes of every open arrangement.
  static constexpr int kOpenArrangements = -2;
  /// Object arrangements the tree holds, in the order it reached them.
  std::size_t arrangementCount() const { return arrangements_.size(); }
  /// Whether arrangement `a` leaves room for the hand at R_goal (ApproachClearance; always false
  /// with KrrtSettings::approachClearance off), judged once, when the tree first reached it.
  bool arrangementOpen(std::size_t a) const { return arrangementOpen_.at(a) != 0; }
  const Node* root() const { return nodes_.empty() ? nullptr : nodes_.front(); }
  /// Every node of the tree, in insertion order (the root first).
  const std::vector<Node*>& nodes() const { return nodes_; }

 private:
  Node* addNode(Node* parent, const WorldState& state, std::vector<double> u, int steps,
                double confidence, UncertaintyRegion region, bool pending = false);
  /// Lines 8-12 for holding `u` for `steps` from `parent` (trial streams of `iteration`): c, and
  /// on c > R_threshold U_E_new and the carried trials. Returns c > R_threshold.
  struct Evaluation {
    double c = 1.0;
    UncertaintyRegion region;
    std::vector<WorldState> particles;
    std::vector<Pose> particleTargets;
  };
  /// Line 7 with KrrtSettings::predictedCandidates: ranks the drawn candidates by prediction
  /// and propagates them in that order until one is valid (`propagate(j, worker)` runs one).
  int searchInPredictedOrder(const Node& near, const Pose& pRand, const Vec3& targetSigma,
                             const std::function<void(std::size_t, int)>& propagate);
  /// `freeMotion`: the nominal propagation was a free motion (its trials may be settled).
  bool evaluateEdge(const Node& parent, const std::vector<double>& u, int steps, std::uint64_t iteration,
                    bool freeMotion, Evaluation& out);
  /// Line 13 for an evaluated node (path confidence and plan validation included).
  void checkGoal(Node& node, std::uint64_t iteration);
  double goalDistanceOf(const Node& node) const;
  /// The arrangement of `state` (created if new, its openness judged with `region`, the U_E of
  /// the parent of the node that reached it); -1 when arrangementBias is 0.
  int arrangementOf(const WorldState& state, const UncertaintyRegion& region);
  /// The cell key of `state`'s object arrangement (kArrangementCell from the start).
  std::vector<int> arrangementKey(const WorldState& state) const;
  /// Whether a node at `state` would open an arrangement no node of the tree is in yet.
  bool opensArrangement(const WorldState& state) const;
  /// The nearest-neighbour structure `nearest(p, arrangement)` searches.
  const std::shared_ptr<ompl::NearestNeighbors<Node*>>& structureOf(int arrangement) const;
  /// Out of nearest-neighbour selection (the node stays owned by nodes_).
  void removeFromSelection(Node* n);
  /// Adds `delta` to the evaluated counts of `n`'s arrangement (and of the open ones).
  void countEvaluated(const Node& n, int delta);
  void freeMemory();

  const ompl::control::SpaceInformation* siC_;
  PlanningContext& context_;
  KrrtSettings settings_;
  RegionBiasedPoseSampler sampler_;
  PushPoseSampler pushSampler_;
  FreeMotionProbe freeProbe_;
  ApproachClearance clearance_;
  std::shared_ptr<ompl::NearestNeighbors<Node*>> nn_;
  /// KrrtSettings::arrangementBias: the movable objects, and per arrangement its cell key, its
  /// nodes in selection and whether it is open; the nodes in selection of every open one.
  std::vector<BodyId> arrangementBodies_;
  std::map<std::vector<int>, int> arrangementIndex_;
  std::vector<std::shared_ptr<ompl::NearestNeighbors<Node*>>> arrangements_;
  std::vector<char> arrangementOpen_;
  std::shared_ptr<ompl::NearestNeighbors<Node*>> openNodes_;
  // Evaluated (passed, still selectable) nodes per arrangement and among the open ones: what
  // the eager order's structures hold, so the arrangement draw asks these, not the structures'
  // sizes, which count pending nodes too.
  std::vector<int> arrangementEvaluated_;
  int openEvaluated_ = 0;
  std::vector<Node*> nodes_;
  Node* solution_ = nullptr;
  mutable omplglue::WorldStateSpace::StateType* query_ = nullptr;
  mutable std::vector<Node*> nearTies_;  ///< nearest()'s scratch list of nodes at the nearest distance

  std::vector<Candidate> candidates_;
  std::vector<WorldState> candidateStates_;
  std::vector<WorldState> trialNear_, trialNew_;
  std::vector<char> trialValid_;
  /// Per candidate or trial of the current search: its counters, added to the context's by
  /// tallyItems once the search knows which items it used.
  std::vector<ProfileCounters> itemCounters_;
  std::vector<char> validationOk_;
  std::function<bool()> stop_;  ///< the termination condition of the running solve()
  /// A propagation of this solve() stopped at T_max (Validity::Interrupted), or plan validation
  /// did: whatever that propagation was deciding is left undecided (no node rejected, no
  /// rejection counted) and solve() ends. Set from worker threads.
  std::atomic<bool> interrupted_{false};
  std::vector<WorldState> validationStates_;  ///< two per worker

  std::uint64_t iterations_ = 0;
  std::uint64_t rejectedByConfidence_ = 0;
  std::uint64_t noValidControl_ = 0;
  std::uint64_t rejectedPlans_ = 0;
  std::uint64_t lazilyRejected_ = 0;
  std::uint64_t settledEdges_ = 0;
  std::uint64_t deadEnds_ = 0;
  std::uint64_t coastRejected_ = 0;
  double bestGoalDistance_ = 0.0;
};

}  // namespace kpmp

// The plan file (JSON). Layout (format_version 1), documented in the README:
// { "format": "kpmp-plan", "format_version": 1,
//   "run": {"path", "hash"}, "scene": {"path", "hash"}, "engine", "seed", "planner",
//   "config": {physics, goal, validity, planner, knowledge}, "content_hash",
//   "solved", "statistics": {...},
//   "start": {time, q, qd, fingers, fingers_vel, bodies: [{pose, twist}], hash},
//   "start_objects": [{name, pose, sigma: [x, y, yaw]}],
//   "edges": [{control, steps, duration, confidence, end_effector, q, state_hash, objects}] }
// Poses are {"xyz": [x, y, z], "quat": [w, x, y, z]} in the world frame (m); doubles are written
// with 17 significant digits, so a plan reads back bit-identically.
#include <algorithm>
#include <sstream>
#include <nlohmann/json.hpp>

#include <climits>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

#include "core/input_file.h"
#include "core/output_file.h"
#include "planner/plan_run.h"

namespace kpmp {

namespace {
// An edge longer than this many steps is not one the planner makes (control_duration is in the
// tens); the bound keeps a corrupted file from replaying for hours.
constexpr long long kMaxPlanEdgeSteps = 1000000;
// Objects and arrays nested deeper than this are refused while parsing.
constexpr int kMaxPlanNesting = 16;
}  // namespace
namespace {
using nlohmann::json;

/// A bad value at `key` (the full dotted key), turned into a Diagnostic naming the plan file by
/// readPlanJson.
struct BadField {
  std::string key;
  std::string message;
};

/// A recorded fileHash: 16 hex digits (either case), returned lower-case; BadField at `field`.
std::string fileHashField(const json& value, const std::string& field, const std::string& what) {
  if (!value.is_string()) throw BadField{field, "must be a string of 16 hex digits, got " + value.dump()};
  std::string h = value.get<std::string>();
  if (h.size() != 16 || h.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw BadField{field, "must be the 16 hex digits of " + what + ", got '" + h + "'"};
  for (char& ch : h) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return h;
}

/// FNV-1a over a text, as 16 hex digits (the hash kpmp records for files and for "config").
std::string textHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return hashToString(h);
}

/// The keys of a plan file content_hash covers: what the replay runs with and reports (the
/// config, the start objects, the edges' controls and recorded outcomes, the statistics, the
/// engine, seed and planner). Not the paths and file hashes, which execute checks on their own.
const char* const kHashedKeys[] = {"engine", "seed", "planner", "config", "solved", "statistics", "start_objects", "edges"};

/// FNV-1a of the hashed keys' values. nlohmann dumps object keys sorted and numbers so that they
/// read back the same: the hash is of the values, not of the file's layout.
std::string contentHash(const json& plan) {
  json hashed = json::object();
  for (const char* key : kHashedKeys)
    if (const auto it = plan.find(key); it != plan.end()) hashed[key] = *it;
  return textHash(hashed.dump());
}

/// json::parse, refusing an object that names a key twice (nlohmann keeps the last one, so a
/// hand-edited duplicate would silently override the value before it). BadField names the key
/// by its path (e.g. "scene.hash", "edges[].steps").
json parseWithoutDuplicateKeys(std::istream& in) {
  struct Container {
    bool array = false;
    std::set<std::string> keys;
    std::string path;
  };
  std::vector<Container> open;
  std::string lastKey;  // path of the key whose value comes next
  auto nameOfNext = [&] {
    std::string name;
    if (!lastKey.empty()) name.swap(lastKey);
    else if (!open.empty() && open.back().array) name = open.back().path + "[]";
    return name;
  };
  json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        // kpmp's plans nest 5 levels deep; a file nested thousands deep is not a plan, and
        // parsing it would take time and memory quadratic in its depth.
        if (depth >= kMaxPlanNesting)
          throw BadField{open.empty() ? "" : open.back().path,
                         "nests deeper than " + std::to_string(kMaxPlanNesting) + " levels (not a kpmp plan file)"};
        const std::string path = nameOfNext();
        open.push_back({event == json::parse_event_t::array_start, {}, path});
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        open.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        Container& object = open.back();
        const std::string full = object.path.empty() ? key : object.path + "." + key;
        if (!object.keys.insert(key).second)
          throw BadField{full, "appears twice in its object; a plan file names each key once"};
        lastKey = full;
        break;
      }
      case json::parse_event_t::value:
        lastKey.clear();
        break;
    }
    return true;
  };
  return json::parse(in, check);
}

/// The integer at `j`, range-checked as the number the file holds: JSON integers are 64-bit
/// (signed or unsigned) and anything larger is a double, so a value that does not fit is
/// reported with its real value instead of wrapping into range (get<int> truncates modulo 2^32).
long long integerIn(const json& j, const std::string& key, long long lo, long long hi) {
  auto fail = [&] {
    throw BadField{key, "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
                            j.dump()};
  };
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi) || static_cast<long long>(u) < lo) fail();
    return static_cast<long long>(u);
  }
  if (!j.is_number_integer()) fail();
  const long long v = j.get<long long>();
  if (v < lo || v > hi) fail();
  return v;
}
int intIn(const json& j, const std::string& key, int lo = INT_MIN, int hi = INT_MAX) {
  return static_cast<int>(integerIn(j, key, lo, hi));
}
/// A non-negative integer of up to 64 bits (a negative one would wrap to 2^64 - |v|).
std::uint64_t unsignedInteger(const json& j, const std::string& key) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer() && j.get<long long>() >= 0) return static_cast<std::uint64_t>(j.get<long long>());
  throw BadField{key, "must be an integer from 0 to 18446744073709551615, got " + j.dump()};
}
/// An optional int key (absent in files written before the key existed): `fallback` then.
int optionalInt(const json& parent, const char* name, const std::string& key, int fallback, int lo, int hi) {
  const auto it = parent.find(name);
  return it == parent.end() ? fallback : intIn(*it, key, lo, hi);
}

json toJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
/// The member `name` of the object `parent`, whose own key is `key`'s parent: a missing member is
/// named at its key ("config.planner.bias: is missing"), not as a parse error of the parent.
const json& member(const json& parent, const char* name, const std::string& key) {
  if (!parent.is_object()) {
    const auto dot = key.rfind('.');
    throw BadField{dot == std::string::npos ? "" : key.substr(0, dot), "must be an object, got " + parent.dump()};
  }
  const auto it = parent.find(name);
  if (it == parent.end()) throw BadField{key, "is missing"};
  return *it;
}

/// The array member `name` of `parent` (an object there would be iterated by its values).
const json& arrayMember(const json& parent, const char* name, const std::string& key) {
  const json& a = member(parent, name, key);
  if (!a.is_array()) throw BadField{key, "must be an array, got " + a.dump().substr(0, 200)};
  return a;
}

/// The number at `key` (a null, which is how an infinite double is written, or a string is named
/// there, not at the object holding it).
double number(const json& j, const std::string& key) {
  if (!j.is_number()) throw BadField{key, "must be a number, got " + j.dump()};
  return j.get<double>();
}
/// `n` numbers at `key`.
std::vector<double> numbers(const json& j, const std::string& key, std::size_t n) {
  if (!j.is_array() || j.size() != n)
    throw BadField{key, "must be an array of " + std::to_string(n) + " numbers, got " + j.dump()};
  std::vector<double> v;
  for (const auto& x : j) v.push_back(number(x, key));
  return v;
}
std::string text(const json& j, const std::string& key) {
  if (!j.is_string()) throw BadField{key, "must be a string, got " + j.dump()};
  return j.get<std::string>();
}
bool flag(const json& j, const std::string& key) {
  if (!j.is_boolean()) throw BadField{key, "must be true or false, got " + j.dump()};
  return j.get<bool>();
}
/// An optional number (absent in files written before the key existed): `fallback` then.
double optionalNumber(const json& parent, const char* name, const std::string& key, double fallback) {
  const auto it = parent.find(name);
  return it == parent.end() ? fallback : number(*it, key);
}
Vec3 vec3(const json& j, const std::string& key) {
  const auto v = numbers(j, key, 3);
  return Vec3(v[0], v[1], v[2]);
}

json toJson(const Pose& p) {
  return json{{"xyz", toJson(p.position)},
              {"quat", json::array({p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()})}};
}
/// Refuses a key kpmp does not write in the object at `where` ("" = the top level): a misspelt
/// key would be ignored and the value it was meant to carry silently taken from elsewhere.
void onlyKeys(const json& j, const std::string& where, std::initializer_list<const char*> keys) {
  if (!j.is_object()) throw BadField{where, "must be an object, got " + j.dump()};
  for (const auto& item : j.items()) {
    bool known = false;
    for (const char* k : keys) known = known || item.key() == k;
    if (!known)
      throw BadField{where.empty() ? item.key() : where + "." + item.key(), "is not a key kpmp writes in a plan file"};
  }
}

/// Refuses a key that the writer's own output `written` does not hold at the same place (one
/// level of nested objects deep), so the reader's list cannot drift from what writePlanJson writes.
void onlyWrittenKeys(const json& j, const std::string& where, const json& written) {
  if (!j.is_object()) throw BadField{where, "must be an object, got " + j.dump()};
  for (const auto& item : j.items()) {
    const std::string key = where + "." + item.key();
    const auto it = written.find(item.key());
    if (it == written.end()) throw BadField{key, "is not a key kpmp writes in a plan file"};
    if (it->is_object() && item.value().is_object())
      for (const auto& inner : item.value().items())
        if (!it->contains(inner.key()))
          throw BadField{key + "." + inner.key(), "is not a key kpmp writes in a plan file"};
  }
}

double finiteAt(const json& j, const std::string& key) {
  const double v = number(j, key);
  if (!std::isfinite(v)) throw BadField{key, "is not finite"};
  return v;
}
std::vector<double> finiteVector(const json& j, const std::string& key) {
  if (!j.is_array()) throw BadField{key, "must be an array of numbers, got " + j.dump()};
  std::vector<double> v;
  for (const auto& x : j) v.push_back(number(x, key));
  for (double x : v)
    if (!std::isfinite(x)) throw BadField{key, "holds a value that is not finite"};
  return v;
}

/// A pose at `key`: finite, with a unit quaternion (written from a normalised one; 1e-6 allows
/// for hand-copied digits, not for a made-up rotation).
Pose pose(const json& j, const std::string& key) {
  onlyKeys(j, key, {"xyz", "quat"});
  const json& q = member(j, "quat", key + ".quat");
  const Vec3 xyz = vec3(member(j, "xyz", key + ".xyz"), key + ".xyz");
  if (!xyz.allFinite()) throw BadField{key + ".xyz", "is not finite"};
  const auto w = numbers(q, key + ".quat", 4);
  const Quat quat(w[0], w[1], w[2], w[3]);
  if (!quat.coeffs().allFinite() || std::abs(quat.norm() - 1.0) > 1e-6)
    throw BadField{key + ".quat", "must be a unit quaternion [w, x, y, z], got " + q.dump()};
  return Pose(xyz, quat);
}

json toJson(const ObjectPoseEstimate& e) {
  return json{{"name", e.name}, {"pose", toJson(e.mean)}, {"sigma", json::array({e.sigmaX, e.sigmaY, e.sigmaYaw})}};
}
ObjectPoseEstimate estimate(const json& j, const std::string& key) {
  onlyKeys(j, key, {"name", "pose", "sigma"});
  ObjectPoseEstimate e;
  e.name = text(member(j, "name", key + ".name"), key + ".name");
  e.mean = pose(member(j, "pose", key + ".pose"), key + ".pose");
  const json& s = member(j, "sigma", key + ".sigma");
  const auto sigma = numbers(s, key + ".sigma", 3);
  e.sigmaX = sigma[0];
  e.sigmaY = sigma[1];
  e.sigmaYaw = sigma[2];
  for (double v : {e.sigmaX, e.sigmaY, e.sigmaYaw})
    if (!(std::isfinite(v) && v >= 0.0))
      throw BadField{key + ".sigma", "must be standard deviations (finite, >= 0), got " + s.dump()};
  return e;
}

json toJson(const WorldState& s) {
  json bodies = json::array();
  for (const auto& b : s.bodies)
    bodies.push_back({{"pose", toJson(b.pose)},
                      {"twist", {{"linear", toJson(b.twist.linear)}, {"angular", toJson(b.twist.angular)}}}});
  return json{{"time", s.time}, {"q", s.q}, {"qd", s.qd}, {"fingers", s.fingers}, {"fingers_vel", s.fingersVel},
              {"bodies", bodies}, {"hash", hashToString(s.hash())}};
}
WorldState worldState(const json& j, const std::string& key) {
  onlyKeys(j, key, {"time", "q", "qd", "fingers", "fingers_vel", "bodies", "hash"});
  WorldState s;
  s.time = finiteAt(member(j, "time", key + ".time"), key + ".time");
  s.q = finiteVector(member(j, "q", key + ".q"), key + ".q");
  s.qd = finiteVector(member(j, "qd", key + ".qd"), key + ".qd");
  // Either list may be the edited one: the message names both.
  if (s.qd.size() != s.q.size())
    throw BadField{key + ".qd", "has " + std::to_string(s.qd.size()) + " joint velocities, but " + key + ".q has " +
                                    std::to_string(s.q.size()) + " joint values; the two lists must match"};
  s.fingers = finiteVector(member(j, "fingers", key + ".fingers"), key + ".fingers");
  s.fingersVel = finiteVector(member(j, "fingers_vel", key + ".fingers_vel"), key + ".fingers_vel");
  for (const auto& b : arrayMember(j, "bodies", key + ".bodies")) {
    const std::string at = key + ".bodies[" + std::to_string(s.bodies.size()) + "]";
    onlyKeys(b, at, {"pose", "twist"});
    BodyState bs;
    bs.pose = pose(member(b, "pose", at + ".pose"), at + ".pose");
    const json& twist = member(b, "twist", at + ".twist");
    onlyKeys(twist, at + ".twist", {"linear", "angular"});
    bs.twist.linear = vec3(member(twist, "linear", at + ".twist.linear"), at + ".twist.linear");
    bs.twist.angular = vec3(member(twist, "angular", at + ".twist.angular"), at + ".twist.angular");
    if (!bs.twist.linear.allFinite() || !bs.twist.angular.allFinite()) throw BadField{at + ".twist", "is not finite"};
    s.bodies.push_back(bs);
  }
  // The recorded hash is the written state's: an edit of any value shows.
  const auto h = j.find("hash");
  if (h == j.end()) throw BadField{key + ".hash", "is missing (it shows whether the state was edited)"};
  if (hashToString(s.hash()) != text(*h, key + ".hash"))
    throw BadField{key + ".hash", "does not match the state recorded with it (an edited plan file?)"};
  return s;
}

std::string pathOf(const std::string& where, const char* name) { return where.empty() ? name : where + "." + name; }
/// The member `name` of the object `parent` found at `where` ("" = the top level), read as the
/// named type; errors name the member's own key ("config.physics.time_step").
double numberAt(const json& parent, const std::string& where, const char* name) {
  const std::string key = pathOf(where, name);
  return number(member(parent, name, key), key);
}
std::string textAt(const json& parent, const std::string& where, const char* name) {
  const std::string key = pathOf(where, name);
  return text(member(parent, name, key), key);
}
bool flagAt(const json& parent, const std::string& where, const char* name) {
  const std::string key = pathOf(where, name);
  return flag(member(parent, name, key), key);
}
int intAt(const json& parent, const std::string& where, const char* name, int lo = INT_MIN, int hi = INT_MAX) {
  const std::string key = pathOf(where, name);
  return intIn(member(parent, name, key), key, lo, hi);
}
std::uint64_t unsignedAt(const json& parent, const std::string& where, const char* name) {
  const std::string key = pathOf(where, name);
  return unsignedInteger(member(parent, name, key), key);
}

json configJson(const RunConfig& c) {
  const auto& p = c.planner;
  return json{
      {"engine", c.engine},
      {"physics", {{"time_step", c.physics.timeStep}, {"solver_iterations", c.physics.solverIterations},
                   {"max_speed", c.physics.maxSpeed}, {"motor_gain", c.physics.motorGain}}},
      {"knowledge", {{"ontology", c.knowledge.ontology}, {"rules", c.knowledge.rules},
                     {"individuals", c.knowledge.individuals}}},
      {"goal", {{"position_tolerance", c.goal.positionTolerance},
                {"orientation_tolerance", c.goal.orientationTolerance},
                {"uncertainty_sigmas", c.goal.uncertaintySigmas}}},
      {"validity", {{"contact_velocity_threshold", c.validity.contactVelocityThreshold},
                    {"target_move_tolerance", c.validity.targetMoveTolerance},
                    {"fall_height", c.validity.fallHeight},
                    {"tilt_limit", c.validity.tiltLimit},
                    {"joint_limit_margin", c.validity.jointLimitMargin},
                    {"self_clearance", c.validity.selfClearance}}},
      {"planner", {{"type", p.type}, {"max_time", p.maxTime}, {"max_iterations", p.maxIterations},
                   {"bias", p.bias}, {"robustness_threshold", p.robustnessThreshold},
                   {"confidence_samples", p.confidenceSamples}, {"control_samples", p.controlSamples},
                   {"control_duration", {p.controlDuration[0], p.controlDuration[1]}},
                   {"velocity_scale", p.velocityScale}, {"rotation_weight", p.rotationWeight},
                   {"steered_controls", p.steeredControls},
                   {"goal_steered_controls", p.goalSteeredControls}, {"goal_bias", p.goalBias},
                   {"push_bias", p.pushBias}, {"arrangement_bias", p.arrangementBias},
                   {"approach_clearance", p.approachClearance}, {"push_pad_inset", p.pushPadInset},
                   {"validation_trials", p.validationTrials},
                   {"validation_success", p.validationSuccess},
                   {"path_confidence", p.pathConfidence},
                   {"predicted_candidates", p.predictedCandidates},
                   {"coast_horizon", p.coastHorizon},
                   {"seed", p.seed}, {"threads", p.threads}}}};
}
void readConfig(const json& j, RunConfig& c) {
  onlyWrittenKeys(j, "config", configJson(RunConfig{}));
  c.engine = textAt(j, "config", "engine");
  const json& ph = member(j, "physics", "config.physics");
  c.physics.timeStep = numberAt(ph, "config.physics", "time_step");
  c.physics.solverIterations = intAt(ph, "config.physics", "solver_iterations", 1);
  c.physics.maxSpeed = numberAt(ph, "config.physics", "max_speed");
  c.physics.motorGain = numberAt(ph, "config.physics", "motor_gain");
  const json& k = member(j, "knowledge", "config.knowledge");
  c.knowledge.ontology = textAt(k, "config.knowledge", "ontology");
  c.knowledge.rules = textAt(k, "config.knowledge", "rules");
  c.knowledge.individuals = textAt(k, "config.knowledge", "individuals");
  const json& g = member(j, "goal", "config.goal");
  c.goal.positionTolerance = numberAt(g, "config.goal", "position_tolerance");
  c.goal.orientationTolerance = numberAt(g, "config.goal", "orientation_tolerance");
  c.goal.uncertaintySigmas = numberAt(g, "config.goal", "uncertainty_sigmas");
  const json& v = member(j, "validity", "config.validity");
  c.validity.contactVelocityThreshold = numberAt(v, "config.validity", "contact_velocity_threshold");
  c.validity.targetMoveTolerance = numberAt(v, "config.validity", "target_move_tolerance");
  c.validity.fallHeight = numberAt(v, "config.validity", "fall_height");
  // Plans written before the tilt check existed were planned without it.
  c.validity.tiltLimit = optionalNumber(v, "tilt_limit", "config.validity.tilt_limit", 0.0);
  // And those written before the margins were planned without them.
  c.validity.jointLimitMargin = optionalNumber(v, "joint_limit_margin", "config.validity.joint_limit_margin", 0.0);
  c.validity.selfClearance = optionalNumber(v, "self_clearance", "config.validity.self_clearance", 0.0);
  const json& p = member(j, "planner", "config.planner");
  auto& q = c.planner;
  q.type = textAt(p, "config.planner", "type");
  q.maxTime = numberAt(p, "config.planner", "max_time");
  q.maxIterations = unsignedAt(p, "config.planner", "max_iterations");
  q.bias = numberAt(p, "config.planner", "bias");
  q.robustnessThreshold = numberAt(p, "config.planner", "robustness_threshold");
  q.confidenceSamples = intAt(p, "config.planner", "confidence_samples", 1);
  q.controlSamples = intAt(p, "config.planner", "control_samples", 1);
  const json& duration = member(p, "control_duration", "config.planner.control_duration");
  if (!duration.is_array() || duration.size() != 2)
    throw BadField{"config.planner.control_duration", "must be [min, max] steps, got " + duration.dump()};
  q.controlDuration = {{intIn(duration[0], "config.planner.control_duration[0]", 1),
                        intIn(duration[1], "config.planner.control_duration[1]", 1)}};
  q.velocityScale = numberAt(p, "config.planner", "velocity_scale");
  q.rotationWeight = numberAt(p, "config.planner", "rotation_weight");
  // Absent in format-1 files written before these keys existed: those plans used the defaults
  // of the time (the current ones, except push sampling, which did not exist).
  q.steeredControls =
      optionalInt(p, "steered_controls", "config.planner.steered_controls", q.steeredControls, 0, INT_MAX);
  q.goalSteeredControls =
      optionalInt(p, "goal_steered_controls", "config.planner.goal_steered_controls", q.goalSteeredControls, 0, INT_MAX);
  q.goalBias = optionalNumber(p, "goal_bias", "config.planner.goal_bias", q.goalBias);
  q.pushBias = optionalNumber(p, "push_bias", "config.planner.push_bias", 0.0);  // before push sampling existed
  q.arrangementBias = optionalNumber(p, "arrangement_bias", "config.planner.arrangement_bias", 0.0);  // before it existed
  q.approachClearance = optionalInt(p, "approach_clearance", "config.planner.approach_clearance", 0, 0, 1);  // the same
  q.pushPadInset = optionalInt(p, "push_pad_inset", "config.planner.push_pad_inset", 0, 0, 1);  // the same
  q.validationTrials =
      optionalInt(p, "validation_trials", "config.planner.validation_trials", q.validationTrials, 0, INT_MAX);
  q.validationSuccess = optionalNumber(p, "validation_success", "config.planner.validation_success", q.validationSuccess);
  q.pathConfidence = optionalInt(p, "path_confidence", "config.planner.path_confidence", 0, 0, 1);
  // Before it existed: all k propagated.
  q.predictedCandidates = optionalInt(p, "predicted_candidates", "config.planner.predicted_candidates", 0, 0, 1);
  q.coastHorizon = optionalNumber(p, "coast_horizon", "config.planner.coast_horizon", 0.0);  // before session 27
  q.seed = unsignedAt(p, "config.planner", "seed");
  q.threads = intAt(p, "config.planner", "threads", 1, kMaxThreads);
}

json statsJson(const PlanStatistics& s) {
  return json{{"solved", s.solved}, {"approximate", s.approximate}, {"planning_time", s.planningTime},
              {"iterations", s.iterations}, {"tree_size", s.treeSize}, {"propagations", s.propagations},
              {"steps", s.steps}, {"trial_steps", s.trialSteps}, {"validity_checks", s.validityChecks},
              {"rejected_by_confidence", s.rejectedByConfidence},
              {"rejected_plans", s.rejectedPlans}, {"no_valid_control", s.noValidControl},
              {"dead_ends", s.deadEnds}, {"coast_rejected", s.coastRejected},
              {"settled_edges", s.settledEdges}, {"refused_draws", s.refusedDraws},
              {"superseded_steps", s.supersededSteps}, {"arrangements", s.arrangements},
              {"open_arrangements", s.openArrangements}, {"start_arrangement_open", s.startArrangementOpen},
              {"engine_step_seconds", s.engineStepSeconds}, {"restore_seconds", s.restoreSeconds},
              {"draw_seconds", s.drawSeconds},
              {"validity_seconds", s.validitySeconds}, {"cpu_seconds", s.cpuSeconds},
              {"best_goal_distance", s.bestGoalDistance}, {"rejections", s.rejections}};
}
void readStats(const json& j, PlanStatistics& s) {
  json written = statsJson(PlanStatistics{});
  written["rejections"] = nullptr;  // its keys are validity names, checked as counts below
  onlyWrittenKeys(j, "statistics", written);
  s.solved = flagAt(j, "statistics", "solved");
  s.approximate = flagAt(j, "statistics", "approximate");
  s.planningTime = numberAt(j, "statistics", "planning_time");
  s.iterations = unsignedAt(j, "statistics", "iterations");
  s.treeSize = unsignedAt(j, "statistics", "tree_size");
  s.propagations = unsignedAt(j, "statistics", "propagations");
  s.steps = unsignedAt(j, "statistics", "steps");
  const auto trialSteps = j.find("trial_steps");  // absent before it was counted
  s.trialSteps = trialSteps == j.end() ? 0 : unsignedInteger(*trialSteps, "statistics.trial_steps");
  s.validityChecks = unsignedAt(j, "statistics", "validity_checks");
  s.rejectedByConfidence = unsignedAt(j, "statistics", "rejected_by_confidence");
  const auto rejected = j.find("rejected_plans");  // absent before plan validation existed
  s.rejectedPlans = rejected == j.end() ? 0 : unsignedInteger(*rejected, "statistics.rejected_plans");
  s.noValidControl = unsignedAt(j, "statistics", "no_valid_control");
  const auto deadEnds = j.find("dead_ends");  // absent before session 27
  s.deadEnds = deadEnds == j.end() ? 0 : unsignedInteger(*deadEnds, "statistics.dead_ends");
  const auto coast = j.find("coast_rejected");  // the same
  s.coastRejected = coast == j.end() ? 0 : unsignedInteger(*coast, "statistics.coast_rejected");
  const auto settled = j.find("settled_edges");  // absent before free-motion trials were settled
  s.settledEdges = settled == j.end() ? 0 : unsignedInteger(*settled, "statistics.settled_edges");
  const auto refused = j.find("refused_draws");  // absent before session 19
  s.refusedDraws = refused == j.end() ? 0 : unsignedInteger(*refused, "statistics.refused_draws");
  const auto superseded = j.find("superseded_steps");  // absent before session 21
  s.supersededSteps = superseded == j.end() ? 0 : unsignedInteger(*superseded, "statistics.superseded_steps");
  // Absent before session 17.
  const auto arrangements = j.find("arrangements");
  s.arrangements = arrangements == j.end() ? 0 : unsignedInteger(*arrangements, "statistics.arrangements");
  const auto open = j.find("open_arrangements");
  s.openArrangements = open == j.end() ? 0 : unsignedInteger(*open, "statistics.open_arrangements");
  if (s.openArrangements > s.arrangements)
    throw BadField{"statistics.open_arrangements", std::to_string(s.openArrangements) + " exceeds statistics.arrangements " +
                                                       std::to_string(s.arrangements)};
  s.startArrangementOpen = j.contains("start_arrangement_open") && flagAt(j, "statistics", "start_arrangement_open");
  s.engineStepSeconds = numberAt(j, "statistics", "engine_step_seconds");
  s.restoreSeconds = numberAt(j, "statistics", "restore_seconds");
  if (j.contains("draw_seconds")) s.drawSeconds = numberAt(j, "statistics", "draw_seconds");  // absent before session 20
  s.validitySeconds = numberAt(j, "statistics", "validity_seconds");
  s.cpuSeconds = numberAt(j, "statistics", "cpu_seconds");
  s.bestGoalDistance = numberAt(j, "statistics", "best_goal_distance");
  const json& rejections = member(j, "rejections", "statistics.rejections");
  if (!rejections.is_object())
    throw BadField{"statistics.rejections", "must be an object of validity name: count, got " + rejections.dump()};
  for (const auto& [name, n] : rejections.items()) {
    // Only the checker's rejection reasons are counted (kpmp plan writes each it met).
    bool known = false;
    for (int v = 1; v < static_cast<int>(Validity::Count); ++v)
      known = known || name == toString(static_cast<Validity>(v));
    if (!known) throw BadField{"statistics.rejections." + name, "is not a rejection reason of the validity checker"};
    s.rejections[name] = unsignedInteger(n, "statistics.rejections." + name);
  }
}

}  // namespace

void writePlanJson(const Plan& plan, const std::string& path) {
  json j;
  j["format"] = "kpmp-plan";
  j["format_version"] = plan.formatVersion;
  j["run"] = {{"path", plan.runPath}, {"hash", plan.runHash}};
  j["scene"] = {{"path", plan.scenePath}, {"hash", plan.sceneHash}};
  if (!plan.robotHash.empty()) j["scene"]["robot_hash"] = plan.robotHash;
  if (!plan.knowledgeHashes.empty()) j["knowledge_hashes"] = plan.knowledgeHashes;
  j["engine"] = plan.engine;
  j["seed"] = plan.seed;
  j["planner"] = plan.plannerType;
  j["config"] = configJson(plan.config);
  j["solved"] = plan.stats.solved;
  j["statistics"] = statsJson(plan.stats);
  j["start"] = toJson(plan.start);
  json start = json::array();
  for (const auto& e : plan.startObjects) start.push_back(toJson(e));
  j["start_objects"] = start;
  json edges = json::array();
  const double dt = plan.config.physics.timeStep;
  for (const auto& e : plan.edges) {
    json objects = json::array();
    for (const auto& o : e.objects) objects.push_back(toJson(o));
    edges.push_back({{"control", e.control}, {"steps", e.steps}, {"duration", e.steps * dt},
                     {"confidence", e.confidence}, {"end_effector", toJson(e.endEffector)}, {"q", e.q},
                     {"state_hash", hashToString(e.stateHash)}, {"objects", objects}});
  }
  j["edges"] = edges;
  j["content_hash"] = contentHash(j);

  writeFileAtomically(path, j.dump(1) + "\n", "plan file");
}

Plan readPlanJson(const std::string& path) {
  std::error_code dirEc;
  if (std::filesystem::is_directory(path, dirEc))
    throw Error(Diagnostic{path, 0, 0, "", "is a directory, not a plan file"});
  if (const std::string problem = inputFileProblem(path); !problem.empty() && problem != "does not exist")
    throw Error(Diagnostic{path, 0, 0, "", problem});
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(Diagnostic{path, 0, 0, "", "cannot open plan file"});
  std::stringstream bytes;
  bytes << file.rdbuf();
  std::istringstream in(bytes.str());
  // nlohmann's lexer reads a NUL byte as the end of the input: whatever follows one would be
  // dropped unread.
  if (const std::string& s = in.str(); s.find('\0') != std::string::npos) {
    const auto nul = s.find('\0');
    const int line = 1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(nul), '\n'));
    throw Error(Diagnostic{path, line, 0, "", "contains a NUL byte (at byte " + std::to_string(nul) +
                                                   "): not a plan file kpmp wrote"});
  }
  Plan plan;
  plan.sourcePath = path;
  bool solvedAtTop = false;
  std::string recordedContentHash;
  std::string contentHashNow;
  // The key being read, so a wrong type or a missing field is reported where it is.
  std::string where;
  try {
    const json j = parseWithoutDuplicateKeys(in);
    if (!j.is_object() || j.value("format", "") != "kpmp-plan")
      throw Error(Diagnostic{path, 0, 0, "format", "not a kpmp plan file"});
    onlyKeys(j, "", {"format", "format_version", "run", "scene", "knowledge_hashes", "engine", "seed", "planner",
                     "config", "content_hash", "statistics", "solved", "start", "start_objects", "edges"});
    where = "format_version";
    plan.formatVersion = intAt(j, "", "format_version");
    if (plan.formatVersion != Plan::kFormatVersion)
      throw Error(Diagnostic{path, 0, 0, "format_version",
                             "unsupported plan format version " + std::to_string(plan.formatVersion) +
                                 " (this kpmp reads " + std::to_string(Plan::kFormatVersion) + ")"});
    where = "run.path";
    const json& runEntry = member(j, "run", "run");
    const json& sceneEntry = member(j, "scene", "scene");
    onlyKeys(runEntry, "run", {"path", "hash"});
    onlyKeys(sceneEntry, "scene", {"path", "hash", "robot_hash"});
    plan.runPath = textAt(runEntry, "run", "path");
    where = "run.hash";
    plan.runHash = textAt(runEntry, "run", "hash");
    where = "scene.path";
    plan.scenePath = textAt(sceneEntry, "scene", "path");
    where = "scene.hash";
    // The hash is what lets execute refuse a plan made for another or an edited scene: without
    // one the check could not be made, so a plan without it is not one kpmp plan writes.
    plan.sceneHash = fileHashField(member(sceneEntry, "hash", "scene.hash"), "scene.hash",
                                   "the scene file's hash (kpmp plan writes it; execute checks the scene against it)");
    where = "scene.robot_hash";
    if (const auto r = sceneEntry.find("robot_hash"); r != sceneEntry.end())  // absent before it was recorded
      plan.robotHash = fileHashField(*r, "scene.robot_hash", "the URDF file's hash");
    where = "knowledge_hashes";
    if (const auto k = j.find("knowledge_hashes"); k != j.end()) {  // absent before they were recorded
      if (!k->is_object())
        throw BadField{"knowledge_hashes", "must be an object of knowledge file: hash, got " + k->dump()};
      for (const auto& [key, value] : k->items()) {
        const std::string field = "knowledge_hashes." + key;
        if (key != "ontology" && key != "rules" && key != "individuals")
          throw BadField{field, "is not a knowledge file (ontology, rules or individuals)"};
        plan.knowledgeHashes[key] = fileHashField(value, field, "the file's hash");
      }
    }
    where = "engine";
    plan.engine = textAt(j, "", "engine");
    where = "seed";
    plan.seed = unsignedAt(j, "", "seed");
    where = "planner";
    plan.plannerType = textAt(j, "", "planner");
    where = "config";
    readConfig(member(j, "config", "config"), plan.config);
    where = "content_hash";
    if (const auto h = j.find("content_hash"); h != j.end()) {  // absent in plans of an earlier kpmp
      recordedContentHash = fileHashField(*h, "content_hash", "the plan's content hash");
      contentHashNow = contentHash(j);
    } else if (!plan.robotHash.empty()) {
      // Every kpmp that records the URDF's hash records the content hash too: deleting it would
      // switch the edit checks off.
      throw BadField{"content_hash", "is missing, but the plan records scene.robot_hash, which kpmp writes only "
                                     "with it (an edited plan file?); re-plan"};
    }
    plan.config.sourcePath = plan.runPath;
    plan.config.scenePath = plan.scenePath;
    where = "statistics";
    readStats(member(j, "statistics", "statistics"), plan.stats);
    where = "solved";
    solvedAtTop = flagAt(j, "", "solved");
    where = "start";
    plan.start = worldState(member(j, "start", "start"), "start");
    where = "start_objects";
    for (const auto& o : arrayMember(j, "start_objects", "start_objects"))
      plan.startObjects.push_back(estimate(o, "start_objects[" + std::to_string(plan.startObjects.size()) + "]"));
    for (const auto& e : arrayMember(j, "edges", "edges")) {
      where = "edges[" + std::to_string(plan.edges.size()) + "]";
      onlyKeys(e, where, {"control", "steps", "duration", "confidence", "end_effector", "q", "state_hash", "objects"});
      PlanEdge edge;
      edge.control = finiteVector(member(e, "control", where + ".control"), where + ".control");
      if (edge.control.size() != plan.start.q.size())
        throw Error(Diagnostic{path, 0, 0, where + ".control",
                               "has " + std::to_string(edge.control.size()) + " joint velocities, the start state " +
                                   std::to_string(plan.start.q.size()) + " joints"});
      for (double u : edge.control)
        if (!std::isfinite(u)) throw Error(Diagnostic{path, 0, 0, where + ".control", "is not finite"});
      edge.steps = static_cast<int>(integerIn(member(e, "steps", where + ".steps"), where + ".steps", 1, kMaxPlanEdgeSteps));
      // duration is steps x the recorded time step, written for readers: an edit of one of the
      // two leaves the replay (which uses steps) other than what the file says.
      // (A time step out of range is reported below, as the recorded parameter it is.)
      if (const auto d = e.find("duration"); d != e.end() && plan.config.physics.timeStep > 0) {
        const double duration = number(*d, where + ".duration");
        const double expected = edge.steps * plan.config.physics.timeStep;
        if (!(std::abs(duration - expected) <= 1e-9 * std::max(1.0, expected)))
          throw BadField{where + ".duration", "is " + d->dump() + " s but steps x config.physics.time_step is " +
                                                  json(expected).dump() + " s (an edited plan file?)"};
      }
      where = "edges[" + std::to_string(plan.edges.size()) + "].confidence";
      edge.confidence = number(member(e, "confidence", where), where);
      // c of Alg. 2 is a fraction of trials (1 for edges the baselines do not evaluate).
      if (!(edge.confidence >= 0.0 && edge.confidence <= 1.0))
        throw BadField{where, "must be a confidence in [0, 1], got " + e.at("confidence").dump()};
      where = "edges[" + std::to_string(plan.edges.size()) + "]";
      edge.endEffector = pose(member(e, "end_effector", where + ".end_effector"), where + ".end_effector");
      edge.q = finiteVector(member(e, "q", where + ".q"), where + ".q");
      if (edge.q.size() != edge.control.size())
        throw BadField{where + ".q", "has " + std::to_string(edge.q.size()) + " joints, the control " +
                                         std::to_string(edge.control.size())};
      const std::string hash = text(member(e, "state_hash", where + ".state_hash"), where + ".state_hash");
      if (hash.empty() || hash.size() > 16 || hash.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
        throw Error(Diagnostic{path, 0, 0, where + ".state_hash", "must be up to 16 hex digits, got '" + hash + "'"});
      edge.stateHash = std::stoull(hash, nullptr, 16);
      for (const auto& o : arrayMember(e, "objects", where + ".objects"))
        edge.objects.push_back(estimate(o, where + ".objects[" + std::to_string(edge.objects.size()) + "]"));
      // Every edge records every scene object, in the start's order.
      bool sameObjects = edge.objects.size() == plan.startObjects.size();
      for (std::size_t i = 0; sameObjects && i < edge.objects.size(); ++i)
        sameObjects = edge.objects[i].name == plan.startObjects[i].name;
      if (!sameObjects)
        throw BadField{where + ".objects", "must name the objects of start_objects, in their order"};
      plan.edges.push_back(std::move(edge));
    }
  } catch (const BadField& e) {
    throw Error(Diagnostic{path, 0, 0, e.key, e.message});
  } catch (const json::exception& e) {
    throw Error(Diagnostic{path, 0, 0, where, std::string("malformed plan file: ") + e.what()});
  } catch (const std::invalid_argument& e) {
    throw Error(Diagnostic{path, 0, 0, where, std::string("malformed plan file: ") + e.what()});
  }
  std::vector<Diagnostic> problems;
  // kpmp plan records the engine, seed and planner it planned with (command-line overrides
  // included) both at the top and in "config", and "solved" both at the top and in "statistics":
  // a file where they differ was edited, and which of the two the replay should trust is unknown.
  auto contradiction = [&](const std::string& key, const std::string& value, const std::string& other,
                           const std::string& otherValue) {
    problems.push_back(Diagnostic{path, 0, 0, key,
                                  "is " + value + " but " + other + " is " + otherValue +
                                      "; kpmp plan writes the same value in both (an edited plan file?)"});
  };
  if (plan.config.engine != plan.engine)
    contradiction("config.engine", "'" + plan.config.engine + "'", "engine", "'" + plan.engine + "'");
  if (plan.config.planner.type != plan.plannerType)
    contradiction("config.planner.type", "'" + plan.config.planner.type + "'", "planner", "'" + plan.plannerType + "'");
  if (plan.config.planner.seed != plan.seed)
    contradiction("config.planner.seed", std::to_string(plan.config.planner.seed), "seed", std::to_string(plan.seed));
  if (plan.stats.solved != solvedAtTop)
    contradiction("statistics.solved", plan.stats.solved ? "true" : "false", "solved", solvedAtTop ? "true" : "false");
  if (plan.stats.solved && plan.stats.approximate)
    problems.push_back(Diagnostic{path, 0, 0, "statistics.approximate",
                                  "is true but statistics.solved is true too; a plan is solved or approximate"});
  // The recorded parameters drive the replay (time step, tolerances): the run file's ranges hold.
  // (The knowledge files are the run file's business: execute reasons with the run it is given.)
  for (Diagnostic d : validateRunParameters(plan.config)) {
    if (d.key.rfind("knowledge.", 0) == 0) continue;
    d.file = path;
    d.key = "config." + d.key;
    problems.push_back(std::move(d));
  }
  if (recordedContentHash != contentHashNow)
    problems.push_back(Diagnostic{path, 0, 0, "content_hash",
                                  "does not match the plan recorded with it (an edited config, edge or statistic?); "
                                  "the replay would not be the plan that was made, so plan again"});
  if (!problems.empty()) throw Error(std::move(problems));
  return plan;
}

}  // namespace kpmp

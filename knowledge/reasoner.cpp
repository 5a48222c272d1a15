// The C++ side of the bridge to SWI-Prolog: embeds the engine once, hands the scene to
// kpmp_bridge:kpmp_reason/2 (knowledge/bridge.pl) as a term, and turns its answer into
// ManipulationKnowledge or kpmp::Error.
#include "knowledge/reasoner.h"

#include <SWI-cpp2.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>
#include <utility>
#include <vector>

#include "knowledge/bridge_pl.h"
#include "knowledge/xml_prescan.h"

namespace kpmp {
namespace {

// ----------------------------------------------------------------------------- term building
// Thin helpers over the C interface: SWI-cpp2.h (9.0) has no n-ary compound or list builder.

PlTerm atomTerm(const std::string& text) {
  PlTerm_var t;
  PlCheck(PL_unify_chars(t.C_, PL_ATOM | REP_UTF8, text.size(), text.data()));
  return t;
}

PlTerm floatTerm(double v) { return PlTerm_float(v); }

PlTerm compound(const char* name, const std::vector<PlTerm>& args) {
  PlTermv av(args.size());
  for (std::size_t i = 0; i < args.size(); ++i) PlCheck(PL_put_term(av[i].C_, args[i].C_));
  PlTerm_var t;
  PlCheck(PL_cons_functor_v(t.C_, PL_new_functor(PL_new_atom(name), args.size()), av.termv()));
  return t;
}

PlTerm listTerm(const std::vector<PlTerm>& items) {
  PlTerm_var list;
  PlCheck(PL_put_nil(list.C_));
  for (auto it = items.rbegin(); it != items.rend(); ++it)
    PlCheck(PL_cons_list(list.C_, it->C_, list.C_));
  return list;
}

PlTerm poseTerm(const Pose& p) {
  const Quat q = p.orientation.normalized();
  return compound("pose",
                  {floatTerm(p.position.x()), floatTerm(p.position.y()), floatTerm(p.position.z()),
                   floatTerm(q.x()), floatTerm(q.y()), floatTerm(q.z()), floatTerm(q.w())});
}

PlTerm shapeTerm(const Shape& s) {
  switch (s.type) {
    case ShapeType::Box:
      return compound("box", {floatTerm(s.size.x()), floatTerm(s.size.y()), floatTerm(s.size.z())});
    case ShapeType::Cylinder:
      return compound("cylinder", {floatTerm(s.radius), floatTerm(s.length)});
    case ShapeType::Sphere:
      return compound("sphere", {floatTerm(s.radius)});
    case ShapeType::Capsule:
      return compound("capsule", {floatTerm(s.radius), floatTerm(s.length)});
  }
  throw Error("knowledge: unknown shape type");
}

// `none` marks a value the model does not give; the rules then report what they miss.
PlTerm optionalFloat(double v) { return v > 0.0 ? floatTerm(v) : atomTerm("none"); }
// A continuous joint has no position limits (+-infinity), which an xsd:double literal cannot hold.
PlTerm finiteOrNone(double v) { return std::isfinite(v) ? floatTerm(v) : atomTerm("none"); }

const char* roleClass(BodyRole role, const std::string& object) {
  switch (role) {
    case BodyRole::Fixed:
      return "FixedObject";
    case BodyRole::Manipulatable:
      return "ManipulatableObject";
    case BodyRole::Target:
      return "TargetObject";
    default:
      break;
  }
  throw Error("knowledge: object '" + object + "' has role " + toString(role) +
              ", expected fixed, manipulatable or target");
}

PlTerm robotFact(const SceneDescription& scene) {
  const RobotModel& robot = *scene.robotModel;
  const GripperGeometry g = gripperGeometry(robot);
  PlTerm gripper =
      compound("gripper", {floatTerm(scene.robot.gripperOpening), optionalFloat(g.maxAperture),
                           optionalFloat(g.fingerLength), optionalFloat(g.fingerWidth),
                           optionalFloat(g.fingerThickness)});
  std::vector<PlTerm> joints;
  auto addJoints = [&](const std::vector<int>& indices, const char* cls) {
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const Joint& j = robot.joints()[indices[i]];
      joints.push_back(
          compound("joint", {atomTerm(j.name), atomTerm(cls), PlTerm_integer(static_cast<long>(i)),
                             finiteOrNone(j.limits.lower), finiteOrNone(j.limits.upper),
                             floatTerm(j.limits.velocity), floatTerm(j.limits.effort)}));
    }
  };
  addJoints(robot.armJoints(), "ArmJoint");
  addJoints(robot.fingerJoints(), "FingerJoint");
  std::vector<PlTerm> links;
  for (const Link& l : robot.links()) {
    if (l.isFrame()) continue;
    std::vector<PlTerm> prims;
    for (const CollisionShape& c : l.collisions)
      prims.push_back(compound("prim", {shapeTerm(c.shape), poseTerm(c.origin)}));
    links.push_back(compound(
        "link", {atomTerm(l.name), l.inertial ? floatTerm(l.inertial->mass) : atomTerm("none"),
                 listTerm(prims)}));
  }
  const std::string name = robot.name().empty() ? std::string("robot") : robot.name();
  return compound("robot", {atomTerm(name), poseTerm(scene.robot.basePose), gripper,
                            listTerm(joints), listTerm(links)});
}

PlTerm sceneFacts(const SceneDescription& scene) {
  std::vector<PlTerm> facts;
  facts.push_back(robotFact(scene));
  facts.push_back(
      compound("table", {shapeTerm(Shape::box(scene.table.size)), poseTerm(scene.table.pose),
                         floatTerm(scene.table.friction), PlTerm_integer(0)}));
  for (const ObjectDescription& o : scene.objects)
    facts.push_back(compound(
        "object", {atomTerm(o.name), atomTerm(roleClass(o.role, o.name)), atomTerm(o.objectClass),
                   shapeTerm(o.shape), poseTerm(o.pose), floatTerm(o.mass), floatTerm(o.friction),
                   PlTerm_integer(static_cast<long>(o.sourceLine))}));
  return listTerm(facts);
}

// ----------------------------------------------------------------------------- term reading

PlTerm arg(const PlTerm& t, int i) {
  PlTerm_var a;
  if (!PL_get_arg(i, t.C_, a.C_)) throw Error("knowledge: malformed answer from the bridge");
  return a;
}

std::string text(const PlTerm& t) {
  char* s = nullptr;
  size_t len = 0;
  if (!PL_get_nchars(t.C_, &len, &s, CVT_ATOM | CVT_STRING | CVT_NUMBER | BUF_STACK | REP_UTF8))
    throw Error("knowledge: malformed answer from the bridge (text expected)");
  return std::string(s, len);
}

double number(const PlTerm& t) {
  double v = 0.0;
  if (!PL_get_float(t.C_, &v)) throw Error("knowledge: malformed answer (number expected)");
  return v;
}

std::vector<PlTerm> items(const PlTerm& list) {
  std::vector<PlTerm> out;
  PlTerm_var head;
  PlTerm_var tail;
  PlCheck(PL_put_term(tail.C_, list.C_));
  while (PL_get_list(tail.C_, head.C_, tail.C_)) {
    PlTerm_var copy;
    PlCheck(PL_put_term(copy.C_, head.C_));
    out.push_back(copy);
  }
  return out;
}

bool isFunctor(const PlTerm& t, const char* name, int arity) {
  return PL_is_functor(t.C_, PL_new_functor(PL_new_atom(name), arity));
}

// region(Rule, box(CX, CY, CZ, HX, HY, HZ)) -> axis-aligned box (validated by the bridge).
Box regionBox(const PlTerm& region, std::string* rule) {
  *rule = text(arg(region, 1));
  const PlTerm b = arg(region, 2);
  Box box;
  box.pose.position = Vec3(number(arg(b, 1)), number(arg(b, 2)), number(arg(b, 3)));
  box.halfExtents = Vec3(number(arg(b, 4)), number(arg(b, 5)), number(arg(b, 6)));
  return box;
}

// The run-file key a user fixes for a problem in `file`: the knowledge file it names, or the
// scene object the message is about.
std::string keyFor(const std::string& file, const std::string& message,
                   const KnowledgeConfig& config, const SceneDescription& scene) {
  if (file == config.rules) return "knowledge.rules";
  if (file == config.ontology) return "knowledge.ontology";
  if (file == config.individuals) return "knowledge.individuals";
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (message.find("object '" + scene.objects[i].name + "'") != std::string::npos)
      return "objects[" + std::to_string(i) + "].class";
  return "knowledge";
}

// kpmp_failed(File, Line | pos(Line, Col), Message) -> Error.
[[noreturn]] void throwFailure(const PlTerm& failed, const std::string& fallbackFile,
                               const KnowledgeConfig& config, const SceneDescription& scene) {
  Diagnostic d;
  d.file = text(arg(failed, 1));
  if (d.file.empty()) d.file = fallbackFile;
  const PlTerm pos = arg(failed, 2);
  if (isFunctor(pos, "pos", 2)) {
    d.line = static_cast<int>(arg(pos, 1).as_long());
    d.column = static_cast<int>(arg(pos, 2).as_long());
  } else if (pos.is_integer()) {
    d.line = static_cast<int>(pos.as_long());
  }
  d.message = text(arg(failed, 3));
  d.key = keyFor(d.file, d.message, config, scene);
  throw Error(d);
}

// ----------------------------------------------------------------------------- the engine

std::mutex& engineMutex() {
  static std::mutex m;
  return m;
}

std::string prologHome() {
  if (const char* env = std::getenv("SWI_HOME_DIR"); env && *env) return env;
  return KPMP_SWIPL_HOME;
}

// A Prolog engine for a calling thread other than the one that initialised Prolog, for the
// duration of one call (so a worker thread that exits leaves no engine behind).
class ThreadEngine {
 public:
  ThreadEngine() {
    if (PL_thread_self() >= 0) return;
    if (PL_thread_attach_engine(nullptr) < 0)
      throw Error("knowledge: cannot attach a Prolog engine to this thread");
    attached_ = true;
  }
  ~ThreadEngine() {
    if (attached_) PL_thread_destroy_engine();
  }
  ThreadEngine(const ThreadEngine&) = delete;
  ThreadEngine& operator=(const ThreadEngine&) = delete;

 private:
  bool attached_ = false;
};

// Called with engineMutex held. Initialises SWI-Prolog on first use, without signal handlers
// (the host owns them), terminal control, init files or packs, and loads the bridge.
void ensureEngine() {
  static bool ready = false;
  if (ready) return;
  if (!PL_is_initialised(nullptr, nullptr)) {
    static std::string home = "--home=" + prologHome();
    // 256 MB of Prolog stacks per thread (SWI's default is 1 GB) is far more than reasoning over
    // a table scene needs. Big integers live on the global stack and GMP cannot be interrupted,
    // so the limit is what stops a rule computing 7**(10**9) at once (it ran 17 s past the rule
    // time limit in 1.2 GB); SWI-Prolog 9.0 has no max_integer_size flag.
    static const char* argv[] = {"kpmp", home.c_str(), "-q", "--no-tty", "--no-packs", "--stack-limit=256m",
                                 "-f",   "none",       "-F", "none",     nullptr};
    // Prolog's signal handling stays on for one reason: SWI-Prolog finds a C-stack overflow
    // (its writer, term_string and the compiler recurse in C on a term's depth) by catching the
    // SIGSEGV on an alternate stack and raises resource_error(c_stack); without the handler a
    // rule's 100000-deep term crashed kpmp. SIGUSR2 stays Prolog's too: it is its thread alert
    // (call_with_time_limit signals the rule's thread with it). Every other signal keeps the
    // host's disposition.
    struct sigaction before[NSIG];
    for (int s = 1; s < NSIG; ++s) sigaction(s, nullptr, &before[s]);
    const bool initialised = PL_initialise(static_cast<int>(sizeof(argv) / sizeof(argv[0]) - 1),
                                           const_cast<char**>(argv));
    for (int s = 1; s < NSIG; ++s)
      if (s != SIGSEGV && s != SIGBUS && s != SIGUSR2 && s != SIGKILL && s != SIGSTOP)
        sigaction(s, &before[s], nullptr);
    if (!initialised)
      throw Error("knowledge: cannot initialise SWI-Prolog (home " + prologHome() +
                  "; set SWI_HOME_DIR to the directory `swipl --dump-runtime-variables` calls "
                  "PLBASE)");
  }
  PlFrame frame;
  PlTerm_var stream;
  PlTerm_string source(knowledge_detail::kBridgeSource);
  PlTerm options = listTerm({compound("stream", {stream}), compound("silent", {atomTerm("true")})});
  try {
    if (!PlCall("open_string", PlTermv(source, stream)) ||
        !PlCall("load_files", PlTermv(atomTerm("kpmp_bridge"), options)) ||
        !PlCall("close", PlTermv(stream)) || !PlCall("kpmp_bridge", "kpmp_init", PlTermv(0)))
      throw Error("knowledge: the built-in Prolog bridge did not load");
  } catch (const PlException& e) {
    throw Error("knowledge: the built-in Prolog bridge did not load: " + e.as_string());
  } catch (const PlFail&) {
    throw Error("knowledge: the built-in Prolog bridge did not load (a term operation failed)");
  }
  ready = true;
}

std::string sceneLabel(const SceneDescription& scene) {
  return scene.sourcePath.empty() ? "<scene " + scene.name + ">" : scene.sourcePath;
}

}  // namespace

GripperGeometry gripperGeometry(const RobotModel& robot) {
  GripperGeometry g;
  if (robot.fingerJoints().empty()) return g;
  const Joint& finger = robot.joints()[robot.fingerJoints().front()];
  // The opening that puts the finger joints at their upper limit: fingerPositionForOpening is
  // monotone and clamps there, so bisect for where it saturates.
  double lo = 0.0, hi = 2.0;
  const double upper = finger.limits.upper;
  if (robot.fingerPositionForOpening(hi) >= upper - 1e-12) {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (robot.fingerPositionForOpening(mid) >= upper - 1e-12 ? hi : lo) = mid;
    }
    g.maxAperture = hi;
  }
  const Link& link = robot.links()[finger.childLink];
  if (!link.collisions.empty()) {
    Vec3 e = 2.0 * link.collisions.front().shape.localHalfExtents();
    std::vector<double> s{e.x(), e.y(), e.z()};
    std::sort(s.begin(), s.end());
    g.fingerThickness = s[0];
    g.fingerWidth = s[1];
    g.fingerLength = s[2];
  }
  return g;
}

namespace {
std::string seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", s);
  return buffer;
}

struct MemoryUse {
  std::uint64_t virtualBytes = 0;
  std::uint64_t residentBytes = 0;  ///< 0 where /proc is not there
};

MemoryUse memoryUse() {
  MemoryUse m;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return m;
  unsigned long size = 0, resident = 0;
  const int n = std::fscanf(f, "%lu %lu", &size, &resident);
  std::fclose(f);
  static const long page = sysconf(_SC_PAGESIZE);
  if (n != 2 || page <= 0) return m;
  m.virtualBytes = static_cast<std::uint64_t>(size) * static_cast<std::uint64_t>(page);
  m.residentBytes = static_cast<std::uint64_t>(resident) * static_cast<std::uint64_t>(page);
  return m;
}

/// Kills every process this one started, and theirs: a child a rule started (shell/1) must
/// not outlive the command the watchdog ends.
void killDescendants() {
  std::vector<std::pair<pid_t, pid_t>> processes;  // (pid, parent pid)
  DIR* dir = opendir("/proc");
  if (!dir) return;
  while (const dirent* entry = readdir(dir)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(entry->d_name));
    if (pid <= 0) continue;
    const std::string path = "/proc/" + std::to_string(pid) + "/stat";
    std::FILE* f = std::fopen(path.c_str(), "r");
    if (!f) continue;
    char buffer[512];
    const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, f);
    std::fclose(f);
    buffer[n] = '\0';
    // "pid (comm) state ppid ...", where comm may hold spaces and parentheses.
    const char* close = std::strrchr(buffer, ')');
    char state = 0;
    int parent = 0;
    if (close && std::sscanf(close + 1, " %c %d", &state, &parent) == 2)
      processes.emplace_back(pid, static_cast<pid_t>(parent));
  }
  closedir(dir);
  std::vector<pid_t> tree{getpid()};
  for (std::size_t i = 0; i < tree.size(); ++i)
    for (const auto& [pid, parent] : processes)
      if (parent == tree[i]) tree.push_back(pid);
  for (std::size_t i = 1; i < tree.size(); ++i) kill(tree[i], SIGKILL);
}

/// 90 % of the address-space limit (ulimit -v), 0 when there is none.
std::uint64_t addressSpaceCeiling() {
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return 0;
  return static_cast<std::uint64_t>(limit.rlim_cur) / 10 * 9;
}

/// ReasonerOptions::exitOnOverrun: ends the process with `late` unless destroyed within
/// `seconds` (0 = disarmed), or with `large` once the process has grown by more than
/// `memoryLimit` bytes since construction or nears the address-space limit (checked every 20 ms).
/// Points file descriptor 1 at stderr while the rules run. The bridge already sends what a rule
/// prints on Prolog's streams to stderr; a rule writing to descriptor 1 itself (a stream opened
/// on it, shell/1) reached stdout, before `kpmp knowledge --json`'s JSON.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    if (saved_ >= 0 && ::dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
  }
  ~StdoutToStderr() {
    if (saved_ < 0) return;
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;

 private:
  int saved_ = -1;
};

class OverrunWatchdog {
 public:
  OverrunWatchdog(double seconds, Diagnostic late, std::size_t memoryLimit, Diagnostic large) {
    if (!(seconds > 0.0)) return;
    const std::uint64_t start = memoryUse().residentBytes;
    const std::uint64_t ceiling = addressSpaceCeiling();
    thread_ = std::thread([this, seconds, late = std::move(late), large = std::move(large), start, memoryLimit,
                           ceiling] {
      const auto deadline = std::chrono::steady_clock::now() +
                            std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(std::min(seconds, 1e9)));  // ~30 years
      std::unique_lock<std::mutex> lock(mutex_);
      while (!finished_) {
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline) exitWith(late);
        done_.wait_until(lock, std::min(deadline, now + std::chrono::milliseconds(20)), [this] { return finished_; });
        const MemoryUse use = memoryUse();
        if (finished_) break;
        if (start > 0 && use.residentBytes > start && use.residentBytes - start > memoryLimit) exitWith(large);
        // Past the address-space limit SWI-Prolog's next allocation aborts the process instead.
        if (ceiling > 0 && use.virtualBytes > ceiling) exitWith(large);
      }
    });
  }
  ~OverrunWatchdog() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
    }
    done_.notify_all();
    thread_.join();
  }
  OverrunWatchdog(const OverrunWatchdog&) = delete;
  OverrunWatchdog& operator=(const OverrunWatchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  bool finished_ = false;
  std::thread thread_;

  [[noreturn]] static void exitWith(const Diagnostic& d) {
    killDescendants();
    std::fprintf(stderr, "error: %s\n", d.format().c_str());
    std::fflush(stderr);
    std::_Exit(kExitBadInput);
  }
};
}  // namespace

ManipulationKnowledge reason(const SceneDescription& scene, const KnowledgeConfig& config,
                             const ReasonerOptions& options) {
  if (!scene.robotModel)
    throw Error("knowledge: scene '" + scene.name +
                "' has no robot model (the rules need the "
                "gripper's aperture and finger size)");
  if (config.ontology.empty() || config.rules.empty())
    throw Error(
        "knowledge: the run names no ontology or no rules file (knowledge.ontology, "
        "knowledge.rules)");
  if (!(options.ruleTimeLimit > 0.0) || !std::isfinite(options.ruleTimeLimit))
    throw Error("knowledge: ruleTimeLimit must be a finite number of seconds > 0");
  const int target = scene.targetIndex();
  checkEntityExpansion(config.ontology, "knowledge.ontology");
  checkNumericLiterals(config.ontology, "knowledge.ontology");
  if (!config.individuals.empty()) {
    checkEntityExpansion(config.individuals, "knowledge.individuals");
    checkNumericLiterals(config.individuals, "knowledge.individuals");
  }

  std::lock_guard<std::mutex> lock(engineMutex());
  // Loading the rules, and per object two rule calls, besides the target region's two.
  const double budget = options.ruleTimeLimit * (3.0 + 2.0 * static_cast<double>(scene.objects.size())) + 5.0;
  OverrunWatchdog watchdog(options.exitOnOverrun ? budget : 0.0,
                           Diagnostic{config.rules, 0, 0, "knowledge.rules",
                                      "the reasoning did not finish within " + seconds(budget) +
                                          " s: a rule, a directive or a file it loads escaped the rule time limit "
                                          "(or the ontology or individuals file never finished parsing)"},
                           options.memoryLimit,
                           Diagnostic{config.rules, 0, 0, "knowledge.rules",
                                      "the reasoning grew kpmp by more than " +
                                          std::to_string(options.memoryLimit >> 20) +
                                          " MB (or to 90 % of its address-space limit): a rule or directive asserts, "
                                          "builds, reads an endless file or raises the stack limit without end (or the "
                                          "ontology or individuals file is far too large)"});
  ensureEngine();
  ThreadEngine threadEngine;
  const StdoutToStderr quietStdout;
  PlFrame frame;  // every term ref of this call is released on return
  try {
    PlTerm request = compound(
        "request", {atomTerm(config.ontology), atomTerm(config.individuals),
                    atomTerm(scene.sourcePath.empty() ? sceneLabel(scene) : scene.sourcePath),
                    atomTerm(config.rules), floatTerm(options.ruleTimeLimit), sceneFacts(scene),
                    atomTerm(scene.objects[target].name)});
    PlTerm_var result;
    if (!PlCall("kpmp_bridge", "kpmp_reason", PlTermv(request, result)))
      // kpmp_reason/2 catches every error, so only abort/0 (or a crash of Prolog) ends here.
      throw Error(Diagnostic{config.rules, 0, 0, "knowledge.rules",
                             "the rules aborted the reasoning (abort/0 or a fatal Prolog error)"});
    if (isFunctor(result, "kpmp_failed", 3)) throwFailure(result, sceneLabel(scene), config, scene);

    ManipulationKnowledge km;
    km.targetRegion = regionBox(arg(result, 1), &km.targetRegionRule);
    std::vector<std::string> inRegion;
    for (const PlTerm& n : items(arg(result, 2))) inRegion.push_back(text(n));
    // Scene order, not the rules' order: the planner's and the user's view of the objects.
    for (const ObjectDescription& o : scene.objects)
      if (std::find(inRegion.begin(), inRegion.end(), o.name) != inRegion.end())
        km.objectsInTargetRegion.push_back(o.name);
    for (const PlTerm& obj : items(arg(result, 3))) {
      ObjectKnowledge ok;
      ok.name = text(arg(obj, 1));
      ok.objectClass = text(arg(obj, 2));
      for (const PlTerm& r : items(arg(obj, 3))) {
        ManipulationRegion region;
        region.box = regionBox(r, &region.rule);
        ok.regions.push_back(std::move(region));
      }
      km.objects.push_back(std::move(ok));
    }
    return km;
  } catch (const PlException& e) {
    Diagnostic d;
    d.file = config.rules;
    d.key = "knowledge.rules";
    d.message = "Prolog error: " + e.as_string();
    throw Error(d);
  } catch (const PlFail&) {
    // PlCheck on a term operation that failed (SWI-cpp2 9.0 throws PlFail, no std::exception):
    // Prolog ran out of memory building or reading a term.
    throw Error(Diagnostic{config.rules, 0, 0, "knowledge.rules",
                           "SWI-Prolog could not build or read a term of the reasoning (out of memory?)"});
  }
}

ManipulationKnowledge reason(const RunConfig& run, const ReasonerOptions& options) {
  if (!run.scene) throw Error("knowledge: run '" + run.sourcePath + "' has no scene");
  return reason(*run.scene, run.knowledge, options);
}

}  // namespace kpmp

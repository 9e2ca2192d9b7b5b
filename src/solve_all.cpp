// solve_all: every solution, from the closed form where the class allows, else from seeded LM
// restarts; 2-pi copies within the limits; sorted by distance from the start.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>

#include "closed_form.hpp"
#include "dhik/error.hpp"
#include "lm_internal.hpp"

namespace dhik {

struct SolutionsAccess {
  using Key = IkSolutions::Key;
  static std::vector<IkSolution>& list(IkSolutions& s) noexcept { return s.solutions_; }
  static std::vector<Key>& order(IkSolutions& s) noexcept { return s.order_; }
  static void set_message(IkSolutions& s, std::string_view text) noexcept {
    const std::size_t n = std::min(text.size(), s.message_.size() - 1);
    std::memcpy(s.message_.data(), text.data(), n);
    s.message_[n] = '\0';
  }
};

IkSolutions::IkSolutions(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 1)) {
  solutions_.reserve(capacity_);
  order_.reserve(capacity_);
}

IkSolutions::IkSolutions(const IkSolutions& other) : IkSolutions(other.capacity_) { *this = other; }

IkSolutions& IkSolutions::operator=(const IkSolutions& other) {
  if (this == &other) return *this;
  status = other.status;
  input_error = other.input_error;
  method = other.method;
  kinematic_class = other.kinematic_class;
  complete = other.complete;
  truncated = other.truncated;
  distinct = other.distinct;
  iterations = other.iterations;
  attempts = other.attempts;
  time_us = other.time_us;
  capacity_ = other.capacity_;
  solutions_.reserve(capacity_);
  order_.reserve(capacity_);
  solutions_.assign(other.solutions_.begin(), other.solutions_.end());
  message_ = other.message_;
  return *this;
}

const IkSolution* IkSolutions::nearest() const noexcept {
  return !solutions_.empty() && solutions_.front().within_limits ? &solutions_.front() : nullptr;
}

const char* shoulder_name(int sign) noexcept { return sign > 0 ? "right" : sign < 0 ? "left" : "-"; }
const char* elbow_name(int sign) noexcept { return sign > 0 ? "up" : sign < 0 ? "down" : "-"; }
const char* wrist_name(int sign) noexcept { return sign > 0 ? "noflip" : sign < 0 ? "flip" : "-"; }

namespace {

using detail::Clock;

void reset(IkSolutions& out) {
  SolutionsAccess::list(out).clear();
  SolutionsAccess::set_message(out, "");
  out.status = IkStatus::invalid_input;
  out.input_error = InputError::none;
  out.method = SolveMethod::numerical;
  out.kinematic_class = KinematicClass::general;
  out.complete = false;
  out.truncated = false;
  out.distinct = 0;
  out.iterations = 0;
  out.attempts = 0;
  out.time_us = 0;
}

/// Every joint's limits span less than a turn (iiwa7), so that a value within them is its one copy
/// (the model holds the limits up to kMaxClosedFormJoints joints).
bool all_joints_narrow(const detail::ClosedFormModel& model, std::size_t n) noexcept {
  return n > 0 && n <= static_cast<std::size_t>(detail::kMaxClosedFormJoints) && model.narrow == (1u << n) - 1;
}

/// Moves s.q's joints to their copies nearest the start, and sets within_limits and distance.
/// kNarrow: all_joints_narrow, so that the test within the limits comes first, before nearest_copy's
/// others.
template <bool kNarrow>
[[gnu::always_inline]] inline void place(const Robot& robot, const detail::ClosedFormModel& model,
                                         const JointVector& start, IkSolution& s) {
  const auto n = static_cast<std::size_t>(robot.dof());
  const bool fast = n <= static_cast<std::size_t>(detail::kMaxClosedFormJoints);
  const double* from = start.data();
  double* q = s.q.data();
  bool within = true;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (kNarrow) {
      if (q[i] >= model.copy_lower[i] && q[i] <= model.copy_upper[i]) {
        sum += detail::distance_term(q[i], from[i]);
        continue;
      }
    }
    double x;
    within = (fast ? detail::nearest_copy(robot, model, i, q[i], from[i], x)
                   : detail::nearest_copy_general(robot.joints()[i], q[i], from[i], x)) &&
             within;
    q[i] = x;
    sum += detail::distance_term(x, from[i]);
  }
  s.within_limits = within;
  s.distance = std::sqrt(sum);
}

void place_nearest(const Robot& robot, const detail::ClosedFormModel& model, const JointVector& start, IkSolution& s) {
  if (all_joints_narrow(model, robot.dof()))
    place<true>(robot, model, start, s);
  else
    place<false>(robot, model, start, s);
}

/// Places entries [0, bases) at their copies nearest the start, then appends the other copies of
/// those within the limits while capacity lasts.
void expand_copies(const Robot& robot, const detail::ClosedFormModel& model, const JointVector& start, bool periodic,
                   IkSolutions& out) {
  constexpr double kTwoPi = 2 * std::numbers::pi, kInverse = 1 / kTwoPi;
  auto& list = SolutionsAccess::list(out);
  const std::size_t bases = list.size();
  const auto n = static_cast<std::size_t>(robot.dof());
  const bool fast = n <= static_cast<std::size_t>(detail::kMaxClosedFormJoints);
  const bool all_narrow = all_joints_narrow(model, n);
  for (std::size_t b = 0; b < bases; ++b) {
    if (all_narrow)
      place<true>(robot, model, start, list[b]);
    else
      place<false>(robot, model, start, list[b]);
  }
  // Only revolute joints with limits (a turn or more wide) have copies.
  if (!periodic || (fast && model.wide == 0)) return;
  std::array<detail::JointCopies, kMaxJoints> copies;
  for (std::size_t b = 0; b < bases; ++b) {
    if (!list[b].within_limits) continue;
    // total: the combinations of the joints' copies; placed_code: the placed one's number in the
    // mixed-radix counter below (joint 0 its lowest digit). In doubles, exact below 2^53, which no
    // count of copies within the capacity reaches (a placed code beyond it is never met).
    double total = 1, placed_code = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      const double v = list[b].q[ii];
      if (fast && !(model.wide & (1u << i))) {
        copies[i] = detail::JointCopies{v, 1, 0, true};
        continue;
      }
      copies[i] = detail::joint_copies(robot.joints()[i], v, start[ii]);
      // The placed value's own index (it is a copy: the difference is a whole number of turns).
      placed_code += detail::round_nearest((v - copies[i].first) * kInverse) * total;
      total *= copies[i].count;
    }
    if (total <= 1) continue;
    // Every combination but the placed one (already listed), as a mixed-radix counter; each
    // joint's squared distance term kept, so that a step updates one joint's value and term.
    std::array<int, kMaxJoints> k{};
    std::array<double, kMaxJoints> value{}, term{};
    double sum = 0, code = 0;
    for (std::size_t i = 0; i < n; ++i) {
      value[i] = copies[i].first;
      term[i] = detail::distance_term(value[i], start[static_cast<Eigen::Index>(i)]);
      sum += term[i];
    }
    for (;; code += 1) {
      if (code != placed_code) {
        if (list.size() >= out.capacity()) {
          out.truncated = true;
          break;
        }
        list.push_back(list[b]);
        IkSolution& s = list.back();
        for (std::size_t i = 0; i < n; ++i) s.q[static_cast<Eigen::Index>(i)] = value[i];
        s.distance = std::sqrt(std::max(sum, 0.0));
      }
      std::size_t i = 0;
      for (; i < n; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        const bool carry = ++k[i] == copies[i].count;
        if (carry) k[i] = 0;
        value[i] = copies[i].first + kTwoPi * k[i];
        sum -= term[i];
        term[i] = detail::distance_term(value[i], start[ii]);
        sum += term[i];
        if (!carry) break;
      }
      if (i == n) break;
    }
  }
}

/// Within the limits first, each group by distance: the keys are sorted, then the solutions moved
/// into place once each (following the permutation's cycles), not swapped at every step.
void sort_solutions(IkSolutions& out) {
  auto& list = SolutionsAccess::list(out);
  auto& order = SolutionsAccess::order(out);
  order.clear();
  constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  for (std::size_t i = 0; i < list.size(); ++i) {
    // One integer comparison instead of three: a distance is >= 0 (its sign bit cleared for -0), and
    // the top bit, free then, puts the solutions outside the limits after those within.
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(list[i].distance) & ~kSign;
    order.push_back(SolutionsAccess::Key{list[i].within_limits ? bits : bits | kSign, static_cast<std::uint32_t>(i)});
  }
  std::sort(order.begin(), order.end(), [](const SolutionsAccess::Key& a, const SolutionsAccess::Key& b) {
    return a.order < b.order || (a.order == b.order && a.index < b.index);
  });
  // order[k].index is the solution that belongs at k; follow each cycle once.
  for (std::size_t start = 0; start < order.size(); ++start) {
    if (order[start].index == start || order[start].index == UINT32_MAX) continue;
    IkSolution held = list[start];
    std::size_t k = start;
    while (true) {
      const std::size_t from = order[k].index;
      order[k].index = UINT32_MAX;  // placed
      if (from == start) {
        list[k] = held;
        break;
      }
      list[k] = list[from];
      k = from;
    }
  }
}

/// Bit i: joint i (of the first 32) lies on one of its limits, as LM's bounded steps leave it.
std::uint32_t joints_on_limits(const Robot& robot, const JointVector& q) noexcept {
  std::uint32_t bits = 0;
  const auto& joints = robot.joints();
  for (std::size_t i = 0; i < joints.size() && i < 32; ++i) {
    if (!joints[i].limits) continue;
    const double v = q[static_cast<Eigen::Index>(i)], lo = joints[i].limits->lower, hi = joints[i].limits->upper;
    if (v <= lo + 1e-12 * (1 + std::abs(lo)) || v >= hi - 1e-12 * (1 + std::abs(hi))) bits |= 1u << i;
  }
  return bits;
}

/// The numerical method's collector: each converged attempt, polished and de-duplicated.
struct Collector {
  const Robot& robot;
  const IkRequest& request;
  IkSolutions& out;
  std::uint32_t fixed = 0;  ///< the held joint's bit: the polish keeps it
  static bool add(void* context, int /*attempt*/, const IkWorkspace& ws) {
    auto& self = *static_cast<Collector*>(context);
    auto& list = SolutionsAccess::list(self.out);
    JointVector q = ws.q;
    PoseError errors;
    bool near = false;
    JointVector polished = q;
    auto polish = [&](std::uint32_t frozen) {
      return detail::polish_and_verify(self.robot, self.request, polished, errors, near, frozen) &&
             self.robot.within_limits(polished, detail::kLimitTolerance);
    };
    bool ok = polish(self.fixed);
    if (!ok) {
      // LM's answer, bounded, can lie on a limit, where the polish's unbounded step goes past it
      // (ur5 reaching for a position: 2 % of its solutions were left at LM's 1e-7): again with the
      // joints on their limits held there.
      const std::uint32_t on_limits = joints_on_limits(self.robot, q) & ~self.fixed;
      if (on_limits != 0) {
        polished = q;
        ok = polish(self.fixed | on_limits);
      }
    }
    if (!ok) {
      // Near a singular valley Newton's full step overshoots (the panda with joint 7 held: LM's
      // answers 1e-7 off where the conditioning is 1e-5, left there): damped steps instead.
      polished = q;
      ok = detail::refine_and_verify(self.robot, self.request, polished, errors, self.fixed) &&
           self.robot.within_limits(polished, detail::kLimitTolerance);
    }
    if (ok)
      q = polished;
    else
      errors = pose_error(self.request.target, detail::fk_unchecked(self.robot, q));
    auto exact = [](double position, double orientation) {
      return position <= detail::kVerifyPosition && orientation <= detail::kVerifyOrientation;
    };
    const bool approximate = !exact(errors.position, errors.orientation);
    for (IkSolution& s : list) {
      if (detail::same_solution(self.robot, s.q, q)) return false;
      // Approximate answers near one another are one near-singular solution: the better is kept.
      if (approximate && !exact(s.position_error, s.orientation_error) &&
          detail::same_solution(self.robot, s.q, q, detail::kSameApproximate)) {
        if (errors.position < s.position_error) {
          s.q = q;
          s.position_error = errors.position;
          s.orientation_error = errors.orientation;
        }
        return false;
      }
    }
    IkSolution s;
    s.q = q;
    s.position_error = errors.position;
    s.orientation_error = errors.orientation;
    s.family = static_cast<int>(list.size());
    list.push_back(s);
    if (list.size() < self.out.capacity()) return false;
    self.out.truncated = true;  // the restarts stop here: the set is full
    return true;
  }
};

/// A solution of a set not known to be complete (LM's, or a near-singular closed form's) is singular
/// where the weighted task Jacobian, the held joint's column left out, is near singular: its
/// smallest singular value below kNearSingular of its largest. The closed form flags its own from
/// its roots; LM's answers near a singularity (a wrist 1e-8 from in line) were left unflagged
/// (audit). So is an answer that the polish could not make exact (kVerify*, on the weighted
/// components): a local minimum of the error above zero has J^T e = 0 with e nonzero, so J loses
/// rank there, and LM stops along the weak direction near one (the panda with joint 7 held: an
/// answer 2.6e-7 off where the ratio is 1.5e-5, 3.4e-7 at the solution 0.005 rad away). Where
/// fewer joints are free than the task has rows, every q would be: none is flagged.
constexpr double kNearSingular = 1e-5;
bool near_singular(const Robot& robot, const IkRequest& request, const JointVector& q, int held_joint) noexcept {
  const auto rows = static_cast<Eigen::Index>((request.weights.array() > 0.0).count());
  if (q.size() - (held_joint >= 0 ? 1 : 0) < rows) return false;
  const detail::MaskedError e =
      detail::masked_error(twist_error(request.target, detail::fk_unchecked(robot, q)), request.weights);
  if (!(e.position <= detail::kVerifyPosition && e.orientation <= detail::kVerifyOrientation)) return true;
  return detail::task_singular_value_ratio_below(robot, request.weights, q, kNearSingular, held_joint);
}

/// What is wrong with solve_all's options (as detail::validate_options'): InputError::options, or none.
InputError validate_all_options(const SolveAllOptions& o, char* message, std::size_t size) noexcept {
  if (o.max_attempts < 1) {
    std::snprintf(message, size, "SolveAllOptions::max_attempts must be >= 1, got %d", o.max_attempts);
    return InputError::options;
  }
  return detail::validate_redundancy_options(o, "SolveAllOptions::", "SolveAllOptions::lm.", message, size);
}

}  // namespace

void solve_all(const Robot& robot, const IkRequest& request, IkWorkspace& ws, IkSolutions& out,
               const SolveAllOptions& options) {
  const auto start_time = Clock::now();
  reset(out);
  out.kinematic_class = classify(robot);  // also when the request is refused
  char message[160];
  auto refuse = [&](InputError e) {
    out.input_error = e;
    SolutionsAccess::set_message(out, message);
    out.time_us = detail::elapsed_us(start_time);
  };
  if (const InputError e = validate_all_options(options, message, sizeof message); e != InputError::none)
    return refuse(e);
  if (const InputError e = detail::validate_request(robot, request, ws, message, sizeof message); e != InputError::none)
    return refuse(e);
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  out.kinematic_class = model.kind;
  const detail::HeldRedundancy held = detail::held_redundancy(robot, model.kind, options, message, sizeof message);
  if (!held.valid) return refuse(InputError::held_joint);
  JointVector start;
  detail::request_start(robot, request, start);
  auto& list = SolutionsAccess::list(out);
  // LM's seeded restarts, every converged attempt collected: the numerical method, and the top-up
  // of a closed-form set not known to be complete. They hold joint `held_joint` (-1: none) at the
  // held value (NaN: the start's), at its copy within the limits.
  auto restarts = [&](int held_joint) {
    const double held_value =
        held_joint >= 0 ? detail::lm_held_value(robot, held_joint, held.locked_value, start[held_joint]) : 0.0;
    Collector collector{robot, request, out, held_joint >= 0 ? 1u << held_joint : 0u};
    const IkResult r = detail::lm_restarts(robot, request, ws, options.lm, options.max_attempts, &Collector::add,
                                           &collector, held_joint, held_value);
    out.iterations = r.iterations;
    out.attempts = r.attempts;
    return r.status;
  };
  detail::BaseSolutions bases;
  if (options.closed_form && detail::closed_form_holds(model.kind, held) &&
      detail::closed_form_applies(model, request.weights) &&
      detail::closed_form_solutions(robot, model, request, start, held.locked_joint, held.locked_value, bases)) {
    out.method = SolveMethod::closed_form;
    // More solutions than room (a set of capacity 1): the best kept, as the sort would order them
    // (within the limits first, then by distance from the start), not the first generated (which
    // kept one outside the limits and called the target unreachable), and the set says so.
    std::array<int, detail::BaseSolutions::kCapacity> chosen;  // [0, room) set where ranked
    const int room = static_cast<int>(std::min<std::size_t>(out.capacity(), static_cast<std::size_t>(bases.count)));
    const bool ranked = room < bases.count;
    if (ranked) {
      out.truncated = true;
      for (int b = 0; b < bases.count; ++b) chosen[static_cast<std::size_t>(b)] = b;
      std::array<std::pair<bool, double>, detail::BaseSolutions::kCapacity> rank;  // (outside, distance)
      for (int b = 0; b < bases.count; ++b) {
        IkSolution s;
        s.q = bases.items[static_cast<std::size_t>(b)].q;
        place_nearest(robot, model, start, s);
        rank[static_cast<std::size_t>(b)] = {!s.within_limits, s.distance};
      }
      std::stable_sort(chosen.begin(), chosen.begin() + bases.count, [&](int x, int y) {
        return rank[static_cast<std::size_t>(x)] < rank[static_cast<std::size_t>(y)];
      });
    }
    for (int k = 0; k < room; ++k) {
      const int b = ranked ? chosen[static_cast<std::size_t>(k)] : k;
      const detail::BaseSolution& base = bases.items[static_cast<std::size_t>(b)];
      IkSolution s;
      s.q = base.q;
      s.position_error = base.position_error;
      s.orientation_error = base.orientation_error;
      s.singular = base.singular;
      s.free_joints = base.free;
      s.branch = base.branch;
      s.family = b;
      list.push_back(s);
    }
    // Not known to be complete (a candidate near the target that did not verify, or a singular one
    // that failed: FUZZING.md, finding 8): LM's restarts add what they find, holding a 7-DoF arm's
    // held joint (elsewhere none is held here: a held joint skips the closed form); not at an arm
    // angle, which they cannot hold.
    if (bases.doubtful && held.locked_joint != detail::kArmAngle) {
      restarts(held.locked_joint);
      for (IkSolution& s : list) s.singular = s.singular || near_singular(robot, request, s.q, held.locked_joint);
    }
    out.distinct = static_cast<int>(list.size());
    expand_copies(robot, model, start, options.periodic_copies, out);
    out.complete = !bases.doubtful && !out.truncated && out.distinct == bases.count;
    out.status = IkStatus::unreachable;
  } else {
    // The numerical method holds a held joint too: any robot's given one, and a 7-DoF arm's given
    // value (a comparison with the closed form's set).
    const IkStatus status = restarts(held.numerical_joint);
    for (IkSolution& s : list) s.singular = near_singular(robot, request, s.q, held.numerical_joint);
    out.distinct = static_cast<int>(list.size());
    expand_copies(robot, model, start, options.periodic_copies, out);
    out.status = status == IkStatus::converged ? IkStatus::unreachable : status;
  }
  sort_solutions(out);
  if (!list.empty() && list.front().within_limits) out.status = IkStatus::converged;
  out.time_us = detail::elapsed_us(start_time);
}

Branch branch_of(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Transform pose = fk(robot, q);  // checks q's length
  if (classify(robot) == KinematicClass::general || !q.allFinite()) return {};
  // The closed form's own set, as solve_all's closed form gives it (a 7-DoF arm holding its default
  // joint at q's value), without the restarts that top up a set not known complete: they carry no
  // labels, and near a singularity they cost a path with labels about 1 ms a point (fuzz_path: 35 ms
  // for 37 points of stanford at its wrist singularity, 0.4 ms without labels).
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  const detail::HeldRedundancy held = detail::held_redundancy(model.kind, robot.dof(), -1, NAN, NAN);
  IkRequest request;
  request.target = pose;
  const JointVector start = q;
  detail::BaseSolutions bases;
  if (!detail::closed_form_holds(model.kind, held) ||
      !detail::closed_form_solutions(robot, model, request, start, held.locked_joint, held.locked_value, bases))
    return {};
  const detail::BaseSolution* best = nullptr;
  double nearest = INFINITY;
  for (int b = 0; b < bases.count; ++b) {
    IkSolution s;
    s.q = bases.items[static_cast<std::size_t>(b)].q;
    place_nearest(robot, model, start, s);
    if (!best || s.distance < nearest) {
      best = &bases.items[static_cast<std::size_t>(b)];
      nearest = s.distance;
    }
  }
  // A free joint (q on a continuum, where the branches meet): no labels. A solution flagged only
  // near a singularity keeps its signs, as solve_all lists them (branch_of said 0, 0, 0 of puma560
  // at q5 = 1e-6, where ik_all gave the solution its labels).
  if (!best || !(nearest <= 1e-6) || best->free != 0) return {};
  return best->branch;
}

Branch branch_of(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, IkWorkspace& /*ws*/,
                 IkSolutions& /*scratch*/) {
  return branch_of(robot, q);
}

bool has_arm_angle(const Robot& robot) noexcept { return detail::closed_form_model(robot).arm.ok; }

double arm_angle(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  if (!model.arm.ok)
    throw Error(ErrorContext{{}, {}, {}, "robot", robot.name()},
                fmt::format("has no arm angle: its kinematic class is {}, not a 7-joint arm with a spherical shoulder "
                            "and wrist and an elbow off their axes",
                            to_string(model.kind)));
  if (q.size() != static_cast<Eigen::Index>(robot.dof()))
    throw Error(ErrorContext{{}, {}, {}, "q", fmt::format("{} values", q.size())},
                fmt::format("arm_angle: q must have {} values, one per joint", robot.dof()));
  if (!q.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return detail::arm_angle_of(model.chain, model.arm, q.data());
}

std::string to_string(const Branch& b) {
  return fmt::format("{}/{}/{}", shoulder_name(b.shoulder), elbow_name(b.elbow), wrist_name(b.wrist));
}

IkSolutions solve_all(const Robot& robot, const IkRequest& request, const SolveAllOptions& options) {
  IkWorkspace ws(robot);
  IkSolutions out;
  solve_all(robot, request, ws, out, options);
  return out;
}

}  // namespace dhik

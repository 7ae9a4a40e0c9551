// pgsel's timing peer: Pinocchio's C++ library on the same URDF as benches/dynamics.rs.
//
// What it measures: the mean wall time of one call, in nanoseconds, of four Pinocchio
// algorithms:
//   fk_ns         forwardKinematics(model, data, q)           joint placements in the world
//   jacobians_ns  computeJointJacobians(model, data, q)       every joint's world Jacobian
//   rnea_ns       rnea(model, data, q, v, a)                  inverse dynamics, with gravity
//   crba_ns       crba(model, data, q)                        the joint-space mass matrix
// These are the counterparts of pgsel's forward_kinematics, compute_joint_jacobians, rnea
// and crba (benches/dynamics.rs), which times the same kind of states the same way.
//
// How: 2000 states are drawn once before any timing: q by pinocchio::randomConfiguration
// (uniform within the URDF's joint limits), v and a uniform in [-1, 1] per joint, from a
// fixed seed so every run times the same states. Each algorithm is called on all 2000
// states in turn, 5 x 200 times over (2,000,000 calls; cycling through many states keeps
// the branch predictor and the caches from specialising on one), every pass over the
// states timed on its own (a round, about a millisecond), and the median round's mean
// per call is printed: the statistic criterion reports for pgsel (the median of its
// samples, stretches of 0.2-20 ms), so that neither side is judged by its least or most
// disturbed stretch on a shared machine. Until issue 17's second round this peer printed
// the fastest of 5 rounds of 200 passes each (PIN_BENCH_STAT=min prints the fastest
// round). PIN_BENCH_PASSES (an environment variable) sets another number of passes per
// fifth, for quicker runs. The clock is std::chrono::steady_clock, read once per round.
//
// Output, one `name value` pair a line (benches/compare_pinocchio.sh parses it):
//   nq 7
//   fk_ns 191.7
//   ...
//
// usage: pin_bench URDF [LAST_CHAIN_JOINT_INDEX | --tip LINK]
// Pinocchio numbers its joints from 1 in URDF order (0 is the universe). Joints with an
// index above LAST_CHAIN_JOINT_INDEX are locked at their neutral value (0 for revolute
// and prismatic joints) and removed, so that for the bundled Panda `7` leaves the seven
// arm joints and locks the two finger joints, as pgsel's model does. With `--tip LINK`
// every joint not on the path from the root to LINK is locked at its neutral value and
// removed (pgsel's model of a robot with TCP LINK: the chain from the root to it, the
// rest locked; for a tree such as Baxter or Tiago, one arm). Without either every joint
// of the URDF stays movable.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pin = pinocchio;

namespace {

constexpr int kStates = 2000;  // distinct states, cycled through
int kPasses = 200;             // 5 x kPasses rounds of one pass each (PIN_BENCH_PASSES)
constexpr int kRounds = 5;     // the median round is reported (PIN_BENCH_STAT=min: the fastest)

struct States {
  std::vector<Eigen::VectorXd> q, v, a;
};

States draw_states(const pin::Model& model) {
  std::srand(7);  // randomConfiguration draws from std::rand
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  States s;
  for (int i = 0; i < kStates; ++i) {
    s.q.push_back(pin::randomConfiguration(model));
    Eigen::VectorXd v(model.nv), a(model.nv);
    for (int j = 0; j < model.nv; ++j) {
      v[j] = unit(gen);
      a[j] = unit(gen);
    }
    s.v.push_back(v);
    s.a.push_back(a);
  }
  return s;
}

// The median over rounds of the mean nanoseconds per call of `call(i)`, i cycling over
// the states. A round is one pass over the states (2000 calls, about a millisecond), and
// there are kRounds * kPasses of them: criterion's estimate on pgsel's side is the median
// of its samples, each a stretch of 0.2-20 ms, so both sides report the median of short
// timed stretches, which a loaded machine's preemptions leave alone (a long round is
// never spared them). PIN_BENCH_STAT=min reports the fastest round instead.
template <typename Call>
double ns_per_call(Call call) {
  std::vector<double> rounds;
  for (int round = 0; round < kRounds * kPasses; ++round) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kStates; ++i) call(i);
    const auto stop = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(stop - start).count();
    rounds.push_back(ns / double(kStates));
  }
  std::sort(rounds.begin(), rounds.end());
  const char* stat = std::getenv("PIN_BENCH_STAT");
  if (stat != nullptr && std::string(stat) == "min") return rounds.front();
  return rounds[rounds.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4 || (argc == 4 && std::string(argv[2]) != "--tip")) {
    std::cerr << "usage: " << argv[0] << " URDF [LAST_CHAIN_JOINT_INDEX | --tip LINK]\n";
    return 2;
  }
  if (const char* p = std::getenv("PIN_BENCH_PASSES")) kPasses = std::max(1, std::atoi(p));
  pin::Model urdf_model;
  try {
    pin::urdf::buildModel(std::string(argv[1]), urdf_model);
  } catch (const std::exception& e) {
    std::cerr << argv[1] << ": " << e.what() << "\n";
    return 2;
  }

  pin::Model model = urdf_model;
  if (argc == 4) {
    const std::string tip = argv[3];
    if (!urdf_model.existFrame(tip)) {
      std::cerr << "no link named " << tip << "\n";
      return 2;
    }
    std::vector<bool> on_path(urdf_model.njoints, false);
    for (pin::JointIndex j = urdf_model.frames[urdf_model.getFrameId(tip)].parentJoint; j > 0;
         j = urdf_model.parents[j]) {
      on_path[j] = true;
    }
    std::vector<pin::JointIndex> locked;
    for (pin::JointIndex j = 1; j < pin::JointIndex(urdf_model.njoints); ++j) {
      if (!on_path[j]) locked.push_back(j);
    }
    if (!locked.empty()) {
      model = pin::buildReducedModel(urdf_model, locked, pin::neutral(urdf_model));
    }
  } else if (argc == 3) {
    char* end = nullptr;
    const long last = std::strtol(argv[2], &end, 10);
    if (*end != '\0' || last < 1 || last >= long(urdf_model.njoints)) {
      std::cerr << "LAST_CHAIN_JOINT_INDEX must be in 1.." << urdf_model.njoints - 1 << "\n";
      return 2;
    }
    std::vector<pin::JointIndex> locked;
    for (long j = last + 1; j < long(urdf_model.njoints); ++j) locked.push_back(pin::JointIndex(j));
    if (!locked.empty()) {
      model = pin::buildReducedModel(urdf_model, locked, pin::neutral(urdf_model));
    }
  }

  pin::Data data(model);
  const States s = draw_states(model);

  std::cout << "nq " << model.nq << std::endl;
  std::cout << "fk_ns "
            << ns_per_call([&](int i) { pin::forwardKinematics(model, data, s.q[i]); })
            << std::endl;
  std::cout << "jacobians_ns "
            << ns_per_call([&](int i) { pin::computeJointJacobians(model, data, s.q[i]); })
            << std::endl;
  std::cout << "rnea_ns "
            << ns_per_call([&](int i) { pin::rnea(model, data, s.q[i], s.v[i], s.a[i]); })
            << std::endl;
  std::cout << "crba_ns "
            << ns_per_call([&](int i) { pin::crba(model, data, s.q[i]); })
            << std::endl;
  return 0;
}

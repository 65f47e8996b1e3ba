// Reference timings for exo's dynamics benchmarks, measured with Pinocchio.
//
// Usage: bench URDF [CALLS_PER_REP [REPS]]
//
// Loads URDF on top of a free-flyer root joint, draws a fixed set of random
// states, and times CRBA, RNEA, ABA, the nonlinear-effects vector and a few
// kinematic quantities with a loop that cycles through those states.  For every algorithm it prints one
// line "name ns_per_call" (the median over REPS repetitions of CALLS_PER_REP
// calls; defaults 100000 and 11).  Lines starting with '#' are informational.
//
// Built and run by scripts/bench-pinocchio.

#include <pinocchio/parsers/urdf.hpp>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kStates = 256;  // power of two: index with a mask
constexpr double kFreeFlyerBound = 1.0;  // metres, for the base translation
constexpr const char *kFrame = "l_sole";  // frame of the frame_* items

struct States {
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

States drawStates(const pinocchio::Model &model, unsigned seed) {
  // randomConfiguration and Eigen's setRandom both draw from std::rand.
  std::srand(seed);
  States s;
  for (std::size_t i = 0; i < kStates; ++i) {
    s.q.push_back(pinocchio::randomConfiguration(model));
    s.v.push_back(Eigen::VectorXd::Random(model.nv));
    s.a.push_back(Eigen::VectorXd::Random(model.nv));
    s.tau.push_back(Eigen::VectorXd::Random(model.nv));
  }
  return s;
}

// Runs `body(k)` for k = 0..calls-1 `reps` times after a warm-up and
// returns the median time per call in nanoseconds.  A template, not a
// std::function, so the loop makes no indirect call of its own.
template <class Body>
double medianNsPerCall(long calls, int reps, Body &&body) {
  using Clock = std::chrono::steady_clock;
  const long warmup = std::max(1000L, calls / 10);
  for (long k = 0; k < warmup; ++k) body(k);
  std::vector<double> per_call;
  per_call.reserve(static_cast<std::size_t>(reps));
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    for (long k = 0; k < calls; ++k) body(k);
    const auto t1 = Clock::now();
    const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
    per_call.push_back(ns / static_cast<double>(calls));
  }
  std::sort(per_call.begin(), per_call.end());
  const std::size_t n = per_call.size();
  return n % 2 == 1 ? per_call[n / 2] : 0.5 * (per_call[n / 2 - 1] + per_call[n / 2]);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s URDF [CALLS_PER_REP [REPS]]\n", argv[0]);
    return 2;
  }
  const std::string urdf = argv[1];
  const long calls = argc > 2 ? std::atol(argv[2]) : 100000;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 11;
  if (calls <= 0 || reps <= 0) {
    std::fprintf(stderr, "CALLS_PER_REP and REPS must be positive\n");
    return 2;
  }

  pinocchio::Model model;
  try {
    pinocchio::urdf::buildModel(urdf, pinocchio::JointModelFreeFlyer(), model);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "failed to load %s: %s\n", urdf.c_str(), e.what());
    return 1;
  }

  // randomConfiguration needs finite bounds.  The free flyer's translation
  // is unbounded by default; its quaternion part is normalised by the
  // sampler whatever the bounds, so [-1, 1] is enough there.  Any other
  // unbounded coordinate gets [-pi, pi].
  {
    const auto &ff = model.joints[1];
    model.lowerPositionLimit.segment(ff.idx_q(), ff.nq()).setConstant(-kFreeFlyerBound);
    model.upperPositionLimit.segment(ff.idx_q(), ff.nq()).setConstant(kFreeFlyerBound);
    for (int i = 0; i < model.nq; ++i) {
      if (!std::isfinite(model.lowerPositionLimit[i])) model.lowerPositionLimit[i] = -M_PI;
      if (!std::isfinite(model.upperPositionLimit[i])) model.upperPositionLimit[i] = M_PI;
    }
  }

  pinocchio::Data data(model);
  const States s = drawStates(model, 42);
  const long mask = static_cast<long>(kStates) - 1;
  const int nv = model.nv;

  // One element of each result goes into the checksum so that no call can be
  // optimised away; reading a single scalar keeps the overhead negligible.
  double checksum = 0.0;

  std::printf("# pinocchio %s, urdf %s\n", PINOCCHIO_VERSION, urdf.c_str());
  std::printf("# nq %d nv %d njoints %d, %zu states, %ld calls x %d reps, median\n",
              model.nq, model.nv, model.njoints, kStates, calls, reps);
  auto report = [&](const char *name, auto &&body) {
    std::printf("%s %.2f\n", name, medianNsPerCall(calls, reps, body));
    std::fflush(stdout);
  };

  report("crba", [&](long k) {
    const long i = k & mask;
    pinocchio::crba(model, data, s.q[i]);
    checksum += data.M(i % nv, nv - 1);
  });
  // exo's CRBA fills the whole symmetric matrix; Pinocchio fills the upper
  // triangle only, so this item adds the copy to the lower triangle.
  report("crba_full", [&](long k) {
    const long i = k & mask;
    pinocchio::crba(model, data, s.q[i]);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    checksum += data.M(nv - 1, i % nv);
  });
  report("rnea", [&](long k) {
    const long i = k & mask;
    pinocchio::rnea(model, data, s.q[i], s.v[i], s.a[i]);
    checksum += data.tau[i % nv];
  });
  report("aba", [&](long k) {
    const long i = k & mask;
    pinocchio::aba(model, data, s.q[i], s.v[i], s.tau[i]);
    checksum += data.ddq[i % nv];
  });
  report("nonlinear_effects", [&](long k) {
    const long i = k & mask;
    pinocchio::nonLinearEffects(model, data, s.q[i], s.v[i]);
    checksum += data.nle[i % nv];
  });
  // Pinocchio also has world-frame variants of CRBA and ABA; they compute
  // the same results and are reported for information only.
  report("crba_world", [&](long k) {
    const long i = k & mask;
    pinocchio::crba(model, data, s.q[i], pinocchio::Convention::WORLD);
    checksum += data.M(i % nv, nv - 1);
  });
  report("aba_world", [&](long k) {
    const long i = k & mask;
    pinocchio::aba(model, data, s.q[i], s.v[i], s.tau[i], pinocchio::Convention::WORLD);
    checksum += data.ddq[i % nv];
  });

  // Counterparts of exo's kinematic benches: world-axes quantities
  // ([linear; angular], i.e. Pinocchio's LOCAL_WORLD_ALIGNED), each call
  // starting from q (and v) as exo's do.
  report("forward_kinematics", [&](long k) {
    const long i = k & mask;
    pinocchio::forwardKinematics(model, data, s.q[i]);
    checksum += data.oMi[model.njoints - 1].translation()[i % 3];
  });
  report("com_jacobian", [&](long k) {
    const long i = k & mask;
    pinocchio::jacobianCenterOfMass(model, data, s.q[i], false);
    checksum += data.Jcom(i % 3, nv - 1);
  });
  if (model.existFrame(kFrame)) {
    const pinocchio::FrameIndex frame = model.getFrameId(kFrame);
    pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, nv);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nv);
    report("frame_jacobian", [&](long k) {
      const long i = k & mask;
      pinocchio::computeFrameJacobian(model, data, s.q[i], frame, pinocchio::LOCAL_WORLD_ALIGNED, J);
      checksum += J(i % 6, nv - 1);
    });
    report("frame_jdot_qdot", [&](long k) {
      const long i = k & mask;
      pinocchio::forwardKinematics(model, data, s.q[i], s.v[i], zero);
      const pinocchio::Motion acc = pinocchio::getFrameClassicalAcceleration(
          model, data, frame, pinocchio::LOCAL_WORLD_ALIGNED);
      checksum += acc.linear()[i % 3];
    });
  } else {
    std::printf("# no frame %s: frame_jacobian and frame_jdot_qdot skipped\n", kFrame);
  }
  std::printf("# checksum %.17g\n", checksum);
  return 0;
}

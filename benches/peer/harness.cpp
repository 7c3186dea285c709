// Step-time and estimate harness for the observers of mikhel1984/ext_observer
// (C++/Eigen, header-only), the closest public peer of ndo:
//
//   MomentumObserver     De Luca's generalized-momentum observer (lib/momentum_observer.h)
//   DisturbanceObserver  Mohammadi et al.'s NDO, Chen's observer with Y = k I
//                        (lib/disturbance_observer.h)
//   DKalmanObserver      Hu et al.'s disturbance Kalman filter (lib/disturbance_kalman_filter.h)
//
// all on ndo's two-link arm, through TwoLinkModel below: this file's own
// implementation of the peer's RobotDynamics interface, written from
// crates/ndo-core/src/two_link/arm.rs (eq. 15 of Chen et al. 2000), with the
// arm's parameters read from the log that peer.py writes.
//
// The peer's code is NOT part of this repository: run.sh compiles this file
// against a checkout of the peer given on its command line (-I PEER_DIR/lib).
//
// Usage:
//   harness time LOG PASSES [ROUND]   median step time per observer, one JSON line each
//   harness allocs LOG                heap allocations per step (build with
//                                     -DNDO_PEER_COUNT_ALLOCS, glibc only)
//   harness estimates LOG OUT.csv [held]
//                                     each observer's estimate at every row of LOG; with
//                                     "held", fed the held torque u_{k-1} instead of tau_k
//
// Each pass resets the observer and steps it once through every row of LOG;
// the passes of the observers take turns, so a change of the machine's load
// touches them all alike.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "disturbance_kalman_filter.h"
#include "disturbance_observer.h"
#include "momentum_observer.h"

#ifdef NDO_PEER_COUNT_ALLOCS
// Every heap allocation goes through malloc (operator new and Eigen's
// aligned_malloc alike): count them by interposing it (glibc).
extern "C" void* __libc_malloc(std::size_t size);
static std::size_t g_mallocs = 0;
extern "C" void* malloc(std::size_t size) {
  ++g_mallocs;
  return __libc_malloc(size);
}
#endif

namespace {

// Keeps the estimates alive so the optimizer cannot drop the steps.
volatile double g_sink = 0.0;

// The arm: J(θ) = [[j1 + 2x cos θ2, j2 + x cos θ2], [j2 + x cos θ2, j3]],
// G(θ, θ̇) = C(θ, θ̇) θ̇ + g(θ) as in ndo's TwoLinkArm.
struct ArmParameters {
  double j1 = 0, j2 = 0, j3 = 0, x = 0, g1 = 0, g2 = 0;
};

class TwoLinkModel final : public RobotDynamics {
public:
  explicit TwoLinkModel(const ArmParameters& arm)
      : p_(arm), m_(2, 2), c_(2, 2), g_(2), friction_(2) {
    m_.setZero();
    c_.setZero();
    g_.setZero();
    friction_.setZero();
  }

  // The interface returns by value, so each call copies (and allocates).
  MatrixJ getM(VectorJ& q) override {
    const double xc = p_.x * std::cos(q(1));
    m_(0, 0) = p_.j1 + 2.0 * xc;
    m_(0, 1) = p_.j2 + xc;
    m_(1, 0) = m_(0, 1);
    m_(1, 1) = p_.j3;
    return m_;
  }

  // C = [[−x s2 θ̇2, −x s2 (θ̇1 + θ̇2)], [x s2 θ̇1, 0]], as TwoLinkArm::coriolis.
  MatrixJ getC(VectorJ& q, VectorJ& qd) override {
    const double hs = p_.x * std::sin(q(1));
    c_(0, 0) = -hs * qd(1);
    c_(0, 1) = -hs * (qd(0) + qd(1));
    c_(1, 0) = hs * qd(0);
    c_(1, 1) = 0.0;
    return c_;
  }

  // Skips the cosines on a horizontal arm (g1 = g2 = 0), as ndo's bias does.
  VectorJ getG(VectorJ& q) override {
    if (p_.g1 != 0.0 || p_.g2 != 0.0) {
      const double g12 = p_.g2 * std::cos(q(0) + q(1));
      g_(0) = p_.g1 * std::cos(q(0)) + g12;
      g_(1) = g12;
    }
    return g_;
  }

  VectorJ getFriction(VectorJ& /*qd*/) override { return friction_; }

  int jointNo() override { return 2; }

private:
  ArmParameters p_;
  MatrixJ m_, c_;
  VectorJ g_, friction_;
};

// The log peer.py writes: "# arm j1=.. j2=.. j3=.. x=.. g1=.. g2=..",
// "# dt=..", a header and one row per sample. The peer takes the torque at
// the sample (tau); ndo takes the input held over the period after it (u).
struct Log {
  ArmParameters arm;
  double dt = 0.0;
  std::vector<double> t;
  std::vector<VectorJ> q, qd, tau, u;

  // The peer fed as in a digital loop instead: at sample k the torque held
  // over the period that just ended, u_{k-1} (u_0 at the first sample).
  void use_held_torque() {
    for (std::size_t k = tau.size(); k-- > 0;) tau[k] = u[k > 0 ? k - 1 : 0];
  }
};

std::map<std::string, double> parse_pairs(const std::string& line) {
  std::map<std::string, double> pairs;
  std::istringstream words(line);
  std::string word;
  while (words >> word) {
    const auto eq = word.find('=');
    if (eq != std::string::npos) {
      pairs[word.substr(0, eq)] = std::stod(word.substr(eq + 1));
    }
  }
  return pairs;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  return fields;
}

Log read_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cannot read " << path << "\n";
    std::exit(2);
  }
  Log log;
  std::string line;
  std::map<std::string, int> column;
  while (std::getline(in, line)) {
    if (line.rfind("# arm", 0) == 0) {
      auto p = parse_pairs(line);
      log.arm = {p.at("j1"), p.at("j2"), p.at("j3"), p.at("x"), p.at("g1"), p.at("g2")};
    } else if (line.rfind("# dt=", 0) == 0) {
      log.dt = parse_pairs(line).at("dt");
    } else if (column.empty()) {
      const auto names = split(line);
      for (std::size_t i = 0; i < names.size(); ++i) column[names[i]] = static_cast<int>(i);
    } else {
      const auto fields = split(line);
      auto at = [&](const char* name) { return std::stod(fields.at(column.at(name))); };
      VectorJ q(2), qd(2), tau(2), u(2);
      q << at("theta1"), at("theta2");
      qd << at("dtheta1"), at("dtheta2");
      tau << at("tau1"), at("tau2");
      u << at("u1"), at("u2");
      log.t.push_back(at("t"));
      log.q.push_back(q);
      log.qd.push_back(qd);
      log.tau.push_back(tau);
      log.u.push_back(u);
    }
  }
  if (log.dt <= 0.0 || log.t.empty()) {
    std::cerr << path << ": no dt or no rows\n";
    std::exit(2);
  }
  return log;
}

// The three observers at the gains of the comparison (README.md).
struct Observers {
  explicit Observers(const Log& log)
      : model(log.arm),
        mo_gain(VectorJ::Constant(2, 50.0)),
        momentum(&model, mo_gain),
        // Y = 0.5 (ξ + 2 β σ) I = 50 I with σ = 1, ξ = 0, β = 50.
        disturbance(&model, 1.0, 0.0, 50.0),
        s(MatrixJ::Zero(2, 2)),
        h(MatrixJ::Identity(2, 2)),
        q_noise(kalman_process_noise(log.dt)),
        r_noise(kalman_measurement_noise()),
        kalman(&model, s, h, q_noise, r_noise) {}

  // ndo's random walk, σ_w = 1 N·m/√s per joint: Van Loan's exact Q over
  // one period, σ_w² [[h³/3, h²/2], [h²/2, h]] per joint. The peer adds Q
  // as given at every step, and its I + dt·A is exact here (A² = 0).
  static MatrixJ kalman_process_noise(double dt) {
    const double w2 = 1.0 * 1.0;
    MatrixJ q = MatrixJ::Zero(4, 4);
    for (int i = 0; i < 2; ++i) {
      q(i, i) = w2 * dt * dt * dt / 3.0;
      q(i, i + 2) = w2 * dt * dt / 2.0;
      q(i + 2, i) = q(i, i + 2);
      q(i + 2, i + 2) = w2 * dt;
    }
    return q;
  }

  // ndo's R̄ = M(q_ref) diag(σ_v²) M(q_ref) at q_ref = 0, σ_v = 0.01 rad/s.
  MatrixJ kalman_measurement_noise() {
    VectorJ zero = VectorJ::Zero(2);
    const MatrixJ m = model.getM(zero);
    const double v2 = 0.01 * 0.01;
    return m * (v2 * MatrixJ::Identity(2, 2)) * m;
  }

  TwoLinkModel model;
  VectorJ mo_gain;
  MomentumObserver momentum;
  DisturbanceObserver disturbance;
  MatrixJ s, h, q_noise, r_noise;
  DKalmanObserver kalman;
};

// One pass of an observer: reset, then every row once; returns ns per step.
// A template, so each observer's call is direct, as in a control loop.
template <class Observer>
double time_pass(Observer& obs, Log& log) {
  using clock = std::chrono::steady_clock;
  const std::size_t rows = log.t.size();
  double keep = 0.0;
  obs.reset();
  const auto start = clock::now();
  for (std::size_t k = 0; k < rows; ++k) {
    keep += obs.getExternalTorque(log.q[k], log.qd[k], log.tau[k], log.dt)(0);
  }
  const auto stop = clock::now();
  g_sink = g_sink + keep;
  return std::chrono::duration<double, std::nano>(stop - start).count() / static_cast<double>(rows);
}

// What the observers spend in the model alone: M, C and G once each.
struct ModelCalls {
  TwoLinkModel& model;
  void reset() {}
  VectorJ getExternalTorque(VectorJ& q, VectorJ& qd, VectorJ& /*tau*/, double /*dt*/) {
    VectorJ out = model.getG(q);
    out(0) += model.getM(q)(0, 0) + model.getC(q, qd)(0, 1);
    return out;
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

const char* const kNames[] = {"momentum", "chen_cI", "kalman", "model_calls"};

// Calls f(name, observer) for each observer in turn.
template <class F>
void each_observer(Observers& o, ModelCalls& calls, F&& f) {
  f(kNames[0], o.momentum);
  f(kNames[1], o.disturbance);
  f(kNames[2], o.kalman);
  f(kNames[3], calls);
}

int run_time(Log& log, int passes, int round) {
  Observers o(log);
  ModelCalls calls{o.model};
  std::map<std::string, std::vector<double>> ns;
  each_observer(o, calls, [&](const char*, auto& obs) { time_pass(obs, log); });  // warm-up
  for (int p = 0; p < passes; ++p) {
    each_observer(o, calls, [&](const char* name, auto& obs) {
      ns[name].push_back(time_pass(obs, log));
    });
  }
  for (const char* name : kNames) {
    const auto& v = ns[name];
    std::printf(
        "{\"impl\": \"peer_cpp\", \"observer\": \"%s\", \"round\": %d, \"median_ns\": %.3f, "
        "\"q1_ns\": %.3f, \"q3_ns\": %.3f, \"passes\": %d, \"steps_per_pass\": %zu}\n",
        name, round, median(v), quantile(v, 0.25), quantile(v, 0.75), passes, log.t.size());
  }
  return 0;
}

int run_allocs(Log& log) {
#ifdef NDO_PEER_COUNT_ALLOCS
  Observers o(log);
  ModelCalls calls{o.model};
  each_observer(o, calls, [&](const char* name, auto& obs) {
    time_pass(obs, log);  // a first pass, in case something is sized once
    obs.reset();
    obs.getExternalTorque(log.q[0], log.qd[0], log.tau[0], log.dt);  // first sample: records
    const std::size_t rows = log.t.size();
    const std::size_t before = g_mallocs;
    double keep = 0.0;
    for (std::size_t k = 1; k < rows; ++k) {
      keep += obs.getExternalTorque(log.q[k], log.qd[k], log.tau[k], log.dt)(0);
    }
    const std::size_t after = g_mallocs;
    g_sink = g_sink + keep;
    std::printf("{\"impl\": \"peer_cpp\", \"observer\": \"%s\", \"allocs_per_step\": %.3f}\n",
                name, static_cast<double>(after - before) / static_cast<double>(rows - 1));
  });
  return 0;
#else
  (void)log;
  std::cerr << "allocs: build with -DNDO_PEER_COUNT_ALLOCS\n";
  return 2;
#endif
}

int run_estimates(Log& log, const std::string& out_path) {
  Observers o(log);
  std::ofstream out(out_path);
  out.precision(17);
  out << "t,momentum1,momentum2,chen_cI1,chen_cI2,kalman1,kalman2\n";
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    const VectorJ m = o.momentum.getExternalTorque(log.q[k], log.qd[k], log.tau[k], log.dt);
    const VectorJ d = o.disturbance.getExternalTorque(log.q[k], log.qd[k], log.tau[k], log.dt);
    const VectorJ f = o.kalman.getExternalTorque(log.q[k], log.qd[k], log.tau[k], log.dt);
    out << log.t[k] << ',' << m(0) << ',' << m(1) << ',' << d(0) << ',' << d(1) << ',' << f(0)
        << ',' << f(1) << '\n';
  }
  return out ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "time" && (argc == 4 || argc == 5)) {
    Log log = read_log(argv[2]);
    return run_time(log, std::atoi(argv[3]), argc == 5 ? std::atoi(argv[4]) : 0);
  }
  if (mode == "allocs" && argc == 3) {
    Log log = read_log(argv[2]);
    return run_allocs(log);
  }
  if (mode == "estimates" && (argc == 4 || (argc == 5 && std::string(argv[4]) == "held"))) {
    Log log = read_log(argv[2]);
    if (argc == 5) log.use_held_torque();
    return run_estimates(log, argv[3]);
  }
  std::cerr << "usage: harness time LOG PASSES [ROUND] | allocs LOG | "
               "estimates LOG OUT.csv [held]\n";
  return 2;
}

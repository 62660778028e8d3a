// SPDX-License-Identifier: MIT
// mocap-bench-root: moves of the simulated actor (locomotion.hpp) through the whole estimate of the root's
// motion, as mocapd makes it: per sensor the orientation filter on the simulator's noisy readings, the
// forward kinematics of the lower body from those orientations, and RootMotion from the feet. Prints a
// table against the simulator's truth: distance travelled, where the move ended, how much a standing foot
// slides, and the heights of the moves that go up and down (each stair's step, the jump's peak, the pelvis
// on the chair). Two modes: "body" (pelvis, thighs, shanks, feet: 7 sensors) and "feet" (the two foot sensors
// alone, pedestrian dead reckoning). The mountings are the simulator's own (a perfect pose calibration), so
// the figures are the estimator's and the filters', not the calibration's.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mocap/clients/body_motion.hpp"
#include "mocap/clients/imu_simulator.hpp"
#include "mocap/clients/locomotion.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/root_motion.hpp"
#include "mocap/program/command_line.hpp"
#include "mocap/program/exit_codes.hpp"

namespace {

namespace mc = mocap::clients;
namespace mf = mocap::filters;
namespace program = mocap::program;

constexpr const char* kLowerBody[] = {"pelvis",  "thigh_l", "shank_l", "foot_l",
                                      "thigh_r", "shank_r", "foot_r"};

struct RunResult {
  std::string path;
  std::string mode;
  std::uint64_t seed = 0;
  double distance_m = 0.0;          ///< truth: the horizontal length of the root's path
  double distance_error_pct = 0.0;  ///< estimate's path length against it
  double end_error_m = 0.0;         ///< horizontal, estimate's end against the truth's end
  double end_error_pct = 0.0;       ///< of the distance
  double skate_median_cm_s = NAN;   ///< horizontal speed of a standing foot (truth: stance), body mode
  double skate_p95_cm_s = NAN;
  std::string height;  ///< stairs, jump, sit: the height figure against the truth's
};

/// The foot's point that the estimate tracks, and where that foot is in the estimate.
struct FootPoints {
  std::array<Eigen::Vector3d, 2> truth;
  std::array<Eigen::Vector3d, 2> estimate;
};

/// Stairs: each step's rise in the estimate against the truth's, from the middle of one stance to the middle
/// of the next (either foot); the worst error over the steps that rise or fall (≥ 10 cm), cm.
std::string step_heights(const std::vector<FootPoints>& feet,
                         const std::vector<std::array<bool, 2>>& contacts) {
  struct Stance {
    std::size_t middle;
    std::size_t side;
  };
  std::vector<Stance> stances;
  for (std::size_t side = 0; side < 2; ++side) {
    std::size_t from = 0;
    for (std::size_t i = 1; i < contacts.size(); ++i) {
      if (contacts[i][side] && !contacts[i - 1][side]) from = i;
      if (!contacts[i][side] && contacts[i - 1][side] && from > 0) stances.push_back({(from + i) / 2, side});
    }
  }
  std::sort(stances.begin(), stances.end(),
            [](const Stance& a, const Stance& b) { return a.middle < b.middle; });
  double worst = 0.0;
  int steps = 0;
  for (std::size_t k = 1; k < stances.size(); ++k) {
    const auto& a = stances[k - 1];
    const auto& b = stances[k];
    const double truth = feet[b.middle].truth[b.side].z() - feet[a.middle].truth[a.side].z();
    if (std::abs(truth) < 0.10) continue;
    const double estimate = feet[b.middle].estimate[b.side].z() - feet[a.middle].estimate[a.side].z();
    worst = std::max(worst, std::abs(estimate - truth));
    ++steps;
  }
  char text[64];
  std::snprintf(text, sizeof text, "%d steps, worst %.1f cm", steps, 100.0 * worst);
  return text;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// "1.23 cm/s", or "–" where the mode has no such figure.
std::string speed_text(double cm_s) {
  if (std::isnan(cm_s)) return "–";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f cm/s", cm_s);
  return text;
}

/// The default filter with `settings` (NAME=VALUE each) applied; nullopt after printing what is wrong.
std::optional<mf::FilterParams> foot_params_from(const char* option,
                                                 const std::vector<std::string>& settings) {
  mf::FilterParams params = *mf::default_params(mf::kFilterNames[0]);
  for (const std::string& setting : settings) {
    const auto equals = setting.find('=');
    const auto error = equals == std::string::npos
                           ? std::optional<std::string>("expected NAME=VALUE")
                           : mf::set_param(params, setting.substr(0, equals), setting.substr(equals + 1));
    if (error) {
      std::fprintf(stderr, "mocap-bench-root: %s %s: %s\n", option, setting.c_str(), error->c_str());
      return std::nullopt;
    }
  }
  if (const auto errors = mf::validate(params); !errors.empty()) {
    for (const auto& e : errors)
      std::fprintf(stderr, "mocap-bench-root: %s %s: %s\n", option, e.field.c_str(), e.message.c_str());
    return std::nullopt;
  }
  return params;
}

RunResult run(mc::Move move, bool body_mode, std::uint64_t seed, double warmup_s,
              const mf::FilterParams& foot_params, bool true_orientations) {
  std::mt19937_64 rng(seed);
  const double heading = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng);
  const mc::BodyMotion body({.heading_rad = heading, .lengths = {}, .warmup_s = warmup_s, .move = move});
  std::vector<std::pair<std::string, std::size_t>> sensors;
  for (const char* name : kLowerBody) {
    const bool foot = std::string_view(name).starts_with("foot");
    if (body_mode || foot) sensors.emplace_back(name, *mc::BodyMotion::segment_index(name));
  }
  mc::ImuSimulatorParams params;
  params.seed = seed;
  mc::ImuSimulator sim(body, sensors, params);
  // The filters of config/full_body.yaml: the default one, the feet's with --foot-set (a slower accelerometer
  // low-pass there).
  const mf::FilterParams filter_params = *mf::default_params(mf::kFilterNames[0]);
  std::vector<std::unique_ptr<mf::OrientationFilter>> filters;
  for (const auto& sensor : sensors)
    filters.push_back(mf::make_filter(sensor.first.starts_with("foot") ? foot_params : filter_params));
  std::vector<std::int64_t> last_stamp(sensors.size(), 0);

  const std::size_t pelvis = *mc::BodyMotion::segment_index("pelvis");
  const std::array<std::size_t, 2> foot = {*mc::BodyMotion::segment_index("foot_l"),
                                           *mc::BodyMotion::segment_index("foot_r")};
  // Foot points (mid-foot) from the pelvis for given orientations: each joint's offset on the way from the
  // foot up to the pelvis, in its parent's orientation.
  const auto foot_points = [&](const std::vector<mf::Quat>& q_SegToE) {
    std::array<Eigen::Vector3d, 2> out;
    for (std::size_t side = 0; side < 2; ++side) {
      out[side] = mf::rotate(q_SegToE[foot[side]], Eigen::Vector3d(0.5 * body.bone_Seg(foot[side])));
      for (std::size_t s = foot[side]; s != pelvis;) {
        const std::size_t parent = *mc::BodyMotion::parent(s);
        out[side] += mf::rotate(q_SegToE[parent], body.joint_Par(s));
        s = parent;
      }
    }
    return out;
  };

  mf::RootMotion root;
  std::vector<Eigen::Vector3d> truth_root, estimated_root;
  std::vector<double> skating;
  std::vector<FootPoints> feet_track;
  std::vector<std::array<bool, 2>> contacts_track;
  std::array<Eigen::Vector3d, 2> last_feet_out;
  std::array<bool, 2> last_contacts{};
  double last_t = 0.0;
  bool started = false;
  const double walk_from = warmup_s;  // filters settle while the actor stands
  const double end = body.locomotion()->end_s() + 1.0;
  for (mc::SimulatedTick tick = sim.next(); tick.t_s < end; tick = sim.next()) {
    std::vector<mf::Quat> q_SegToE(mc::BodyMotion::segment_count(), mf::Quat(1.0, 0.0, 0.0, 0.0));
    std::array<std::optional<std::size_t>, 2> foot_sensor;
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      const auto& sample = tick.samples[i];
      filters[i]->update(sample);
      const auto& s = sim.sensors()[i];
      const mf::Quat q_StoE = true_orientations
                                  ? mf::quat_mul(tick.truth[s.segment].pose.q_SegToE, s.q_StoSeg)
                                  : filters[i]->orientation();
      q_SegToE[s.segment] = mf::quat_mul(q_StoE, mf::quat_conj(s.q_StoSeg));
      for (std::size_t side = 0; side < 2; ++side) {
        if (s.segment != foot[side]) continue;
        foot_sensor[side] = i;
        const double dt =
            last_stamp[i] == 0 ? 0.0 : 1e-9 * static_cast<double>(sample.stamp_ns - last_stamp[i]);
        if (started) root.update_foot(side, sample.gyr_S, sample.acc_S, q_StoE, dt);
      }
      last_stamp[i] = sample.stamp_ns;
    }
    if (tick.t_s < walk_from) continue;
    const double dt = started ? tick.t_s - last_t : 0.0;
    last_t = tick.t_s;
    std::vector<mc::SegmentPose> truth(tick.truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) truth[i] = tick.truth[i].pose;
    const auto contacts = *body.contacts(tick.t_s);
    Eigen::Vector3d truth_point;
    std::array<Eigen::Vector3d, 2> feet_out;
    if (body_mode) {
      const auto r = foot_points(q_SegToE);
      if (!started) root.reset(truth[pelvis].p_E);
      root.update_body({r[0], r[1]}, dt);
      truth_point = truth[pelvis].p_E;
      for (std::size_t side = 0; side < 2; ++side) feet_out[side] = root.state().p_E + r[side];
    } else {
      std::vector<mf::Quat> q_truth(truth.size());
      for (std::size_t i = 0; i < truth.size(); ++i) q_truth[i] = truth[i].q_SegToE;
      // The feet's midpoint (each foot's sensor point): what foot-only mode tracks.
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (std::size_t side = 0; side < 2; ++side) {
        mid += 0.5 * (truth[foot[side]].p_E +
                      mf::rotate(truth[foot[side]].q_SegToE, sim.sensors()[*foot_sensor[side]].r_Seg));
      }
      if (!started) root.reset(mid);
      root.update_feet_only({true, true}, dt);
      truth_point = mid;
    }
    if (started && body_mode) {
      for (std::size_t side = 0; side < 2; ++side) {
        if (contacts[side] && last_contacts[side] && dt > 0.0)
          skating.push_back(100.0 * (feet_out[side] - last_feet_out[side]).head<2>().norm() / dt);
      }
    }
    FootPoints points;
    for (std::size_t side = 0; side < 2; ++side) {
      // The points each mode tracks: the mid-foot by the chain (body), the sensor (feet only).
      const auto& sensor = sim.sensors()[*foot_sensor[side]];
      const Eigen::Vector3d r_Seg =
          body_mode ? Eigen::Vector3d(0.5 * body.bone_Seg(foot[side])) : sensor.r_Seg;
      points.truth[side] = truth[foot[side]].p_E + mf::rotate(truth[foot[side]].q_SegToE, r_Seg);
      points.estimate[side] = body_mode ? feet_out[side] : root.foot(side).state().p_E;
    }
    feet_track.push_back(points);
    contacts_track.push_back(contacts);
    last_feet_out = feet_out;
    last_contacts = contacts;
    started = true;
    truth_root.push_back(truth_point);
    estimated_root.push_back(root.state().p_E);
  }
  RunResult r;
  r.path = std::string(mc::move_name(move));
  r.mode = body_mode ? "body" : "feet";
  r.seed = seed;
  r.distance_m = mc::horizontal_length(truth_root);
  r.distance_error_pct = 100.0 * (mc::horizontal_length(estimated_root) - r.distance_m) / r.distance_m;
  r.end_error_m = (estimated_root.back() - truth_root.back()).head<2>().norm();
  r.end_error_pct = 100.0 * r.end_error_m / r.distance_m;
  r.skate_median_cm_s = quantile(skating, 0.5);
  r.skate_p95_cm_s = quantile(skating, 0.95);
  const auto z_range = [](const std::vector<Eigen::Vector3d>& path, bool highest) {
    double z = path.front().z();
    for (const auto& p : path) z = highest ? std::max(z, p.z()) : std::min(z, p.z());
    return z - (highest ? path.front().z() : 0.0);
  };
  char text[96];
  switch (move) {
    case mc::Move::kStairs:
      r.height = step_heights(feet_track, contacts_track);
      break;
    case mc::Move::kJump:
      std::snprintf(text, sizeof text, "peak %+.1f cm (truth %+.1f)", 100.0 * z_range(estimated_root, true),
                    100.0 * z_range(truth_root, true));
      r.height = text;
      break;
    case mc::Move::kSit:
      if (body_mode) {
        std::snprintf(text, sizeof text, "pelvis down to %.3f m (truth %.3f)", z_range(estimated_root, false),
                      z_range(truth_root, false));
        r.height = text;
      }
      break;
    default:
      break;
  }
  return r;
}

/// "+1.23 %" of a distance, or "–" where the move does not travel (turn, jump, sit).
std::string percent_text(double pct, double distance_m, bool with_sign) {
  if (distance_m < 1.0) return "–";
  char text[32];
  std::snprintf(text, sizeof text, with_sign ? "%+.2f %%" : "%.2f %%", pct);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-bench-root: the simulator's moves (walks straight 20 m, round a 5 m-radius circle and a closed "
      "53 m "
      "stadium loop; a turn on the spot; stairs; a 3 m/s run; side steps; a standing jump; sitting down) "
      "through "
      "the orientation filters and the root's motion estimate, against the truth: prints a table."};
  program::add_conventions(app, "mocap-bench-root", "Exits 0 after printing the table.");
  std::vector<std::uint64_t> seeds = {101, 102, 103};
  std::vector<std::string> moves;
  for (const mc::Move move : mc::kMoves) moves.emplace_back(mc::move_name(move));
  const std::vector<std::string> all_moves = moves;
  std::vector<std::string> modes = {"body", "feet"};
  double warmup_s = 10.0;
  std::vector<std::string> body_foot_filter = {"accel_filter_tau=1.5"};
  std::vector<std::string> feet_only_filter = {"accel_filter_tau=0", "accel_gate=0.5", "accel_gate_rate=0.5",
                                               "rest_time=0.1", "rest_filter_tau=0.05"};
  std::string orientations = "filters";
  app.add_option("--seeds", seeds, "simulator seeds (mountings, noise, the walk's heading)")
      ->capture_default_str();
  app.add_option("--moves", moves, "the simulator's moves (mocap-sim --move)")
      ->check(CLI::IsMember(all_moves))
      ->capture_default_str();
  app.add_option("--modes", modes, "body (7 lower-body sensors) and/or feet (the two foot sensors alone)")
      ->check(CLI::IsMember({"body", "feet"}))
      ->capture_default_str();
  app.add_option("--warmup", warmup_s, "seconds the actor stands first, while the filters settle")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--orientations", orientations,
                 "filters (each sensor's filter on its noisy readings) or truth (the simulator's own "
                 "orientations: the root estimator's errors alone)")
      ->check(CLI::IsMember({"filters", "truth"}))
      ->capture_default_str();
  app.add_option("--foot-set", body_foot_filter,
                 "body mode: the foot filters' parameters as NAME=VALUE (config/full_body.yaml's feet), "
                 "repeatable, as mocap-eval --set; mocap-eval --help lists them")
      ->capture_default_str();
  app.add_option("--feet-only-set", feet_only_filter,
                 "feet mode: the foot filters' parameters (config/feet_only.yaml's), as --foot-set")
      ->capture_default_str();
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  const auto body_foot_params = foot_params_from("--foot-set", body_foot_filter);
  const auto feet_only_params = foot_params_from("--feet-only-set", feet_only_filter);
  if (!body_foot_params || !feet_only_params) return program::kExitUsage;

  std::printf(
      "| move | mode | seed | distance (m) | distance error | end error | end error / distance | "
      "skating median | skating p95 | height |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (const auto& move_name : moves) {
    mc::Move move = mc::Move::kStraight;
    if (!mc::parse_move(move_name, move)) return program::kExitUsage;
    for (const auto& mode : modes) {
      for (const std::uint64_t seed : seeds) {
        const bool body_mode = mode == "body";
        const RunResult r = run(move, body_mode, seed, warmup_s,
                                body_mode ? *body_foot_params : *feet_only_params, orientations == "truth");
        std::printf("| %s | %s | %llu | %.2f | %s | %.3f m | %s | %s | %s | %s |\n", r.path.c_str(),
                    r.mode.c_str(), static_cast<unsigned long long>(r.seed), r.distance_m,
                    percent_text(r.distance_error_pct, r.distance_m, true).c_str(), r.end_error_m,
                    percent_text(r.end_error_pct, r.distance_m, false).c_str(),
                    speed_text(r.skate_median_cm_s).c_str(), speed_text(r.skate_p95_cm_s).c_str(),
                    r.height.empty() ? "–" : r.height.c_str());
        std::fflush(stdout);
      }
    }
  }
  return program::kExitOk;
}

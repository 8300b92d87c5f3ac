#include "gapf/planning/potential.hpp"

#include "potential_near.hpp"

#include <algorithm>
#include <cmath>

namespace gapf::planning {

double attractivePotential(double d_goal, const PotentialConfig& cfg) { return cfg.c * cfg.k_att * d_goal * d_goal; }

Vec3 attractiveForce(const Vec3& p, const Vec3& goal, const PotentialConfig& cfg) {
  // 2 c k d * unit(goal - p) == 2 c k (goal - p)
  return 2.0 * cfg.c * cfg.k_att * (goal - p);
}

double repulsivePotential(double d, double rho, const PotentialConfig& cfg) {
  if (d > rho) return 0.0;
  d = std::max(d, cfg.min_distance);
  const double b = 1.0 / d - 1.0 / rho;
  return cfg.c * cfg.k_rep * b * b;
}

Vec3 repulsiveForce(double d, double rho, const Vec3& away, const PotentialConfig& cfg) {
  if (d > rho) return Vec3::Zero();
  d = std::max(d, cfg.min_distance);
  return (2.0 * cfg.c * cfg.k_rep / (d * d)) * (1.0 / d - 1.0 / rho) * away;
}

namespace {
// Eq. 9's phi and its derivative from e = exp(-d_goal), so that one exp can serve both.
double goalWeightFromExp(double e) { return 1.0 / (1.0 + e) - 0.5; }
double goalWeightDerivativeFromExp(double e) { return e / ((1.0 + e) * (1.0 + e)); }
}  // namespace

double goalWeight(double d_goal) { return goalWeightFromExp(std::exp(-d_goal)); }

double goalWeightDerivative(double d_goal) { return goalWeightDerivativeFromExp(std::exp(-d_goal)); }

double weightedRepulsivePotential(double d, double rho, double d_goal, const PotentialConfig& cfg) {
  return repulsivePotential(d, rho, cfg) * goalWeight(d_goal);
}

Vec3 repulsiveForceAway(double d, double rho, double d_goal, const Vec3& away, const PotentialConfig& cfg) {
  return repulsiveForce(d, rho, away, cfg) * goalWeight(d_goal);
}

Vec3 repulsiveForceToGoal(double d, double rho, double d_goal, const Vec3& to_goal, const PotentialConfig& cfg) {
  return repulsivePotential(d, rho, cfg) * goalWeightDerivative(d_goal) * to_goal;
}

namespace {

// Clearance beyond the safety radius, and the obstacle's threat distance from that same surface.
double inflatedDistance(const NearObstacle& o, double safety_radius) { return o.distance - safety_radius; }

}  // namespace

ForceField totalForce(const ThreatField& world, const Vec3& p, const Vec3& goal, double safety_radius,
                      const PotentialConfig& cfg, std::vector<NearObstacle>& scratch) {
  world.nearObstacles(p, world.maxThreatDistance() + safety_radius, scratch);
  return detail::forceFromNear(p, goal, safety_radius, cfg, scratch);
}

ForceField detail::forceFromNear(const Vec3& p, const Vec3& goal, double safety_radius, const PotentialConfig& cfg,
                                 const std::vector<NearObstacle>& scratch) {
  ForceField f;
  f.attractive = attractiveForce(p, goal, cfg);
  const double d_goal = (goal - p).norm();
  const Vec3 to_goal = d_goal > 0.0 ? Vec3((goal - p) / d_goal) : Vec3::Zero();
  // Eq. 9's phi and its derivative depend on d_goal only: once per call, not per obstacle, and
  // only when an obstacle is within its threat distance; one exp(-d_goal) serves both.
  double phi = 0.0, dphi = 0.0;
  bool weights = false;
  for (const NearObstacle& o : scratch) {
    const double d = inflatedDistance(o, safety_radius);
    if (d > o.threat_distance) continue;
    if (cfg.goal_weighting) {
      if (!weights) {
        const double e = std::exp(-d_goal);
        phi = goalWeightFromExp(e);
        dphi = goalWeightDerivativeFromExp(e);
        weights = true;
      }
      // Eq. 10: F_rep = F_rep1 + F_rep2.
      f.repulsive += repulsiveForce(d, o.threat_distance, o.direction, cfg) * phi;
      f.repulsive += repulsivePotential(d, o.threat_distance, cfg) * dphi * to_goal;
    } else {
      f.repulsive += repulsiveForce(d, o.threat_distance, o.direction, cfg);
    }
  }
  return f;
}

double totalPotential(const ThreatField& world, const Vec3& p, const Vec3& goal, double safety_radius,
                      const PotentialConfig& cfg, std::vector<NearObstacle>& scratch) {
  const double d_goal = (goal - p).norm();
  double u = attractivePotential(d_goal, cfg);
  world.nearObstacles(p, world.maxThreatDistance() + safety_radius, scratch);
  const double phi = cfg.goal_weighting ? goalWeight(d_goal) : 0.0;  // Eq. 9, once per call
  for (const NearObstacle& o : scratch) {
    const double d = inflatedDistance(o, safety_radius);
    u += cfg.goal_weighting ? repulsivePotential(d, o.threat_distance, cfg) * phi
                            : repulsivePotential(d, o.threat_distance, cfg);
  }
  return u;
}

}  // namespace gapf::planning

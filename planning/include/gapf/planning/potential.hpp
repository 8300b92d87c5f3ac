#pragma once
// The potential-field equations of the paper, one named function each (SPEC "Potential fields").
//
// Distances: d(X, X_t) is the clearance between the UAV and the obstacle: the distance to the
// obstacle's surface minus the UAV safety radius (obstacles are inflated by the safety radius, the
// usual configuration-space view). Repulsion therefore grows without bound as the UAV's safety
// sphere touches a surface, and rho_i is measured from the same inflated surface.
// Directions: `away` is the unit vector from the obstacle towards X (= the gradient of d(X, X_t));
// `to_goal` is the unit vector from X towards the goal (= -gradient of d(X, X_e)).
#include "gapf/common/frames.hpp"
#include "gapf/planning/config.hpp"
#include "gapf/planning/world_interfaces.hpp"

#include <vector>

namespace gapf::planning {

// Eq. 1: U_att = c * k_att * d(X, X_e)^2.
double attractivePotential(double d_goal, const PotentialConfig& cfg);
// Eq. 3: F_att = -grad U_att = 2 c k_att d(X, X_e) * unit(X_e - X).
Vec3 attractiveForce(const Vec3& p, const Vec3& goal, const PotentialConfig& cfg);

// Eq. 2 / Eq. 8: U_rep = c k_rep (1/d - 1/rho)^2 for d <= rho, else 0.
double repulsivePotential(double d, double rho, const PotentialConfig& cfg);
// Eq. 4: F_rep = 2 c k_rep / d^2 * (1/d - 1/rho) * away, for d <= rho, else 0.
Vec3 repulsiveForce(double d, double rho, const Vec3& away, const PotentialConfig& cfg);

// Eq. 9, corrected (SPEC): phi(X, X_e) = 1/(1 + e^-d) - 1/2, in [0, 1/2). The paper prints the
// negative of this, which would turn repulsion into attraction.
double goalWeight(double d_goal);
// d phi / d d_goal = e^-d / (1 + e^-d)^2 (the factor in Eq. 12).
double goalWeightDerivative(double d_goal);

// Eq. 9 with phi: U_rep = c k_rep (1/d - 1/rho)^2 phi(d_goal), for d <= rho.
double weightedRepulsivePotential(double d, double rho, double d_goal, const PotentialConfig& cfg);
// Eq. 11: F_rep1 = 2 c k_rep / d^2 (1/d - 1/rho) phi(d_goal) * away  (pushes away from the obstacle).
Vec3 repulsiveForceAway(double d, double rho, double d_goal, const Vec3& away, const PotentialConfig& cfg);
// Eq. 12: F_rep2 = c k_rep (1/d - 1/rho)^2 e^-d_goal / (1 + e^-d_goal)^2 * to_goal (pulls towards
// the goal; this is -grad of phi times the bracket, so it points to the goal).
Vec3 repulsiveForceToGoal(double d, double rho, double d_goal, const Vec3& to_goal, const PotentialConfig& cfg);

// Eq. 5 evaluated against a world: F_all = F_att + sum_i F_rep_i, with Eq. 10 (F_rep1 + F_rep2)
// when cfg.goal_weighting, else Eq. 4. `scratch` is reused between calls to avoid allocation.
struct ForceField {
  Vec3 attractive = Vec3::Zero();
  Vec3 repulsive = Vec3::Zero();
  Vec3 total() const { return attractive + repulsive; }
};
ForceField totalForce(const ThreatField& world, const Vec3& p, const Vec3& goal, double safety_radius,
                      const PotentialConfig& cfg, std::vector<NearObstacle>& scratch);
// U = U_att + sum_i U_rep_i (same weighting rule), used by IRRT's sample test (Alg. 2).
double totalPotential(const ThreatField& world, const Vec3& p, const Vec3& goal, double safety_radius,
                      const PotentialConfig& cfg, std::vector<NearObstacle>& scratch);

}  // namespace gapf::planning

#pragma once
// The contact law of the paper (§2; DESIGN.md §1), as a small parameter struct plus pure functions
// (the evaluator pattern): the pair traversal in pair_forces.hpp is written once and takes the law as
// a template argument.
//
// Normal:     f_n = k_n δ + η_n δ̇ − f0 while δ > 0, η_n = 2ζ√(m_eff k_n) with
//             ζ = −ln e / √(π² + ln² e), so every pair of sizes rebounds with restitution e.
//             With an adhesion range r_a > 0 (a sensitivity option, issue 11; 0 is the paper's law) the
//             adhesion −f0 also acts while the surfaces are apart by less than r_a (−r_a < δ ≤ 0),
//             with no spring, dashpot or friction there.
// Tangential: Cundall–Strack spring of stiffness k_t on the accumulated tangential stretch ξ, capped
//             by Coulomb: |f_t| ≤ μ f_cap, where f_cap is the elastic normal load k_n δ (default), the
//             total normal force f_n, or the damped load |k_n δ + η_n δ̇| (LAMMPS's granular pair).
// Units: forces in Pd², stiffness in Pd, lengths in d, times in t_i (d = ρ = P = 1).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/enum_names.hpp"

namespace granmix::dem {

enum class FrictionCap { elastic, total, damped };
inline constexpr common::EnumName<FrictionCap> friction_cap_names[] = {
    {FrictionCap::elastic, "elastic"}, {FrictionCap::total, "total"}, {FrictionCap::damped, "damped"}};

struct LinearSpringDashpot {
  double normal_stiffness = 1e4;      // k_n/(Pd)
  double tangential_stiffness = 5e3;  // k_t/(Pd)
  double damping_ratio = 0.0;         // ζ, from restitution_to_damping_ratio
  double friction = 0.5;              // μ
  double adhesion = 0.0;              // f0/(Pd²) = C
  double adhesion_range = 0.0;  // r_a [d]: adhesion acts while −r_a < δ ≤ 0 too (0: in contact only)
  FrictionCap friction_cap = FrictionCap::elastic;
};

// How far apart two surfaces still interact [d]: the adhesion range when there is adhesion, else 0
// (the pair search and the Verlet list reach this far beyond contact).
inline double interaction_reach(const LinearSpringDashpot& law) {
  return law.adhesion > 0.0 ? law.adhesion_range : 0.0;
}

// ζ of a linear spring–dashpot whose binary collisions rebound with restitution e (0 < e ≤ 1).
inline double restitution_to_damping_ratio(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

// Duration of a binary collision between masses m_i, m_j (no adhesion): t_c = π / (ω0 √(1 − ζ²)).
inline double contact_time(const LinearSpringDashpot& law, double effective_mass) {
  const double natural_frequency = std::sqrt(law.normal_stiffness / effective_mass);
  return std::numbers::pi / (natural_frequency * std::sqrt(1.0 - law.damping_ratio * law.damping_ratio));
}

// Kinematics of one contact, in its local frame: n points from grain i to grain j, t = (−n_y, n_x).
struct ContactKinematics {
  double overlap;  // δ = R_i + R_j − |r_ij| [d]: > 0 in contact, > −r_a within the adhesion range
  double approach_velocity;    // δ̇ = −(v_j − v_i)·n at the contact point [d/t_i]
  double tangential_velocity;  // (v_j − v_i)·t at the contact point, including spin [d/t_i]
  double effective_mass;       // m_i m_j / (m_i + m_j) [ρd³]
};

// Force on grain j in the local frame (−this acts on i).
struct ContactForce {
  double normal;      // along n, positive = repulsive [Pd²]
  double tangential;  // along t [Pd²]
};

inline double normal_damping(const LinearSpringDashpot& law, const ContactKinematics& contact) {
  return 2.0 * law.damping_ratio * std::sqrt(contact.effective_mass * law.normal_stiffness);
}

// Spring and dashpot in contact, adhesion in contact and within its range (a select, not a branch; the
// contact expression is the paper law's as it always was, so its results are unchanged to the bit).
inline double normal_force(const LinearSpringDashpot& law, const ContactKinematics& contact) {
  const double in_contact = law.normal_stiffness * contact.overlap +
                            normal_damping(law, contact) * contact.approach_velocity - law.adhesion;
  return contact.overlap > 0.0 ? in_contact : -law.adhesion;
}

// Updates the tangential stretch ξ [d] over dt and returns the contact force. When the trial spring
// force exceeds the Coulomb bound the contact slides, and ξ is reset so that the spring carries exactly
// the sliding force (Cundall & Strack 1979). Written with selects, not branches, so that the pair loop
// evaluates it for many contacts at once (SIMD).
inline ContactForce contact_force(const LinearSpringDashpot& law, const ContactKinematics& contact,
                                  double& tangential_stretch, double dt) {
  const double f_normal = normal_force(law, contact);
  const double elastic_load = law.normal_stiffness * contact.overlap;
  const double f_cap =
      law.friction_cap == FrictionCap::elastic ? elastic_load
      : law.friction_cap == FrictionCap::total
          ? f_normal
          : std::abs(elastic_load + normal_damping(law, contact) * contact.approach_velocity);
  // No friction apart (within the adhesion range): the slide below then resets the stretch to zero.
  const double max_friction = contact.overlap > 0.0 ? law.friction * std::max(f_cap, 0.0) : 0.0;
  const double stretch = tangential_stretch + contact.tangential_velocity * dt;
  const double f_trial = -law.tangential_stiffness * stretch;
  const bool slides = std::abs(f_trial) > max_friction;
  const double f_tangential = slides ? std::copysign(max_friction, f_trial) : f_trial;
  tangential_stretch = slides ? -f_tangential / law.tangential_stiffness : stretch;
  return {f_normal, f_tangential};
}

// Elastic energy stored in one contact [Pd³]: normal and tangential springs.
inline double contact_elastic_energy(const LinearSpringDashpot& law, double overlap,
                                     double tangential_stretch) {
  return 0.5 * law.normal_stiffness * overlap * overlap +
         0.5 * law.tangential_stiffness * tangential_stretch * tangential_stretch;
}

}  // namespace granmix::dem

// Binary contacts against theory: restitution, energy conservation, rolling, adhesive rest.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/shear_cell.hpp"
#include "test_support.hpp"

using namespace granmix::dem;
using granmix::dem::testing::Grain;
using granmix::dem::testing::make_box;
using granmix::dem::testing::make_particles;

namespace {

ShearCellParameters collision_parameters() {
  ShearCellParameters params;
  params.grains_x = 4;
  params.grains_y = 4;
  return params;
}

// Head-on collision of two grains; returns the restitution −(relative normal velocity after)/(before).
double measured_restitution(const ShearCellParameters& params, double radius_a, double radius_b) {
  const double approach_speed = 0.1;  // [d/t_i], well below the elastic wave speed √(k_n/m) d
  const double gap = 0.01;
  auto particles =
      make_particles({{5.0, 5.0, 0.5 * approach_speed, 0.0, 0.0, radius_a},
                      {5.0 + radius_a + radius_b + gap, 5.0, -0.5 * approach_speed, 0.0, 0.0, radius_b}});
  ShearCell cell(params, std::move(particles), make_box(20.0, 20.0));
  cell.set_barostat(false);
  // Run until the grains have separated again (contact lasts ≈ t_c ≈ 0.02 t_i).
  const auto steps = static_cast<std::int64_t>(
      (gap / approach_speed + 10.0 * cell.derived().contact_time_min) / cell.time_step());
  cell.run(steps);
  const auto& p = cell.particles();
  EXPECT_EQ(cell.neighbor_list().pairs().tangential_stretch.size(), 1u);
  return (p.vx[1] - p.vx[0]) / approach_speed;
}

}  // namespace

// The dashpot η_n = 2ζ√(m_eff k_n) makes e independent of the masses. Contacts start and end between
// steps and the damping force uses half-step velocities, so e carries an O(dt/t_c) error whose sign
// depends on the phase of the contact start. Sweep (three pairs, n = steps per t_c of the 0.8 pair):
// n=12: 0.464–0.477, n=25: 0.498–0.515, n=50: 0.504–0.507, n=100: 0.501–0.503, i.e. |Δe|/e ≲ 0.8/n.
// At the default n = 25 the tolerance is 4%.
TEST(Contacts, BinaryCollisionRestitutionIsMassIndependent) {
  constexpr double tolerance = 0.04;
  const auto params = collision_parameters();
  for (auto [ra, rb] : {std::pair{0.4, 0.4}, std::pair{0.4, 0.6}, std::pair{0.6, 0.6}}) {
    const double e = measured_restitution(params, ra, rb);
    EXPECT_NEAR(e, params.restitution, tolerance * params.restitution) << "pair " << 2 * ra << ", " << 2 * rb;
  }
}

// Same collision with finer steps converges to the exact restitution (first order in dt).
TEST(Contacts, RestitutionConvergesWithTimeStep) {
  auto params = collision_parameters();
  params.steps_per_contact_time = 25;
  const double coarse = std::abs(measured_restitution(params, 0.4, 0.6) - params.restitution);
  params.steps_per_contact_time = 100;
  const double fine = std::abs(measured_restitution(params, 0.4, 0.6) - params.restitution);
  EXPECT_LT(fine, 0.5 * coarse + 1e-6);
}

// e = 1 and μ = 0: the dynamics is Hamiltonian; velocity Verlet keeps total energy within O(dt²).
// A random gas of 64 grains colliding for 2000 steps drifts by < 1e-4 of its energy at n = 25
// (measured 2e-5); 1e-3 leaves room for seeds and still fails on any dissipative bug (a wrong sign in
// the dashpot loses > 10%).
TEST(Contacts, ElasticFrictionlessCollisionsConserveEnergy) {
  constexpr double tolerance_relative = 1e-3;
  auto params = collision_parameters();
  params.restitution = 1.0;
  params.friction = 0.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> velocity(-0.5, 0.5);
  std::vector<Grain> grains;
  for (int gx = 0; gx < 8; ++gx)
    for (int gy = 0; gy < 8; ++gy)
      grains.push_back({1.0 + 1.5 * gx, 1.0 + 1.5 * gy, velocity(rng), velocity(rng), velocity(rng), 0.5});
  ShearCell cell(params, make_particles(grains), make_box(12.0, 12.0));
  cell.set_barostat(false);
  auto energy = [&] {
    const auto m = cell.measure();
    return m.kinetic_energy + m.rotational_energy + m.elastic_energy;
  };
  const double initial = energy();
  // In chunks, to see that grains did collide (elastic energy stored at some point), so the energy
  // check covers contacts and not only free flight.
  constexpr int chunks = 20;
  double max_elastic = 0.0;
  for (int chunk = 0; chunk < chunks; ++chunk) {
    cell.run(2000 / chunks);
    max_elastic = std::max(max_elastic, cell.measure().elastic_energy);
  }
  EXPECT_NEAR(energy(), initial, tolerance_relative * initial);
  EXPECT_GT(max_elastic, 0.0) << "no contact formed: the test did not exercise the contact law";
}

// A disc sliding without spin on a (locally flat) grain at rest, held on by adhesion, ends rolling
// without slipping at v = v0 / (1 + I/(m R²)) = 2v0/3 (angular momentum about the contact point is
// conserved: friction acts through it). Once stuck, the undamped tangential spring keeps
// v and ωR oscillating about that state (period ≈ 2π√(m/(3k_t)) ≈ 0.045 t_i), so the test averages
// over 0.5 t_i ≈ 11 periods. The grain below has R = 400 d, so curvature shifts the answer by O(d/R),
// and 6.4·10⁵ times the small one's mass (every grain has ρ = 1), so its recoil shifts it by ~10⁻⁶;
// the residual oscillation over a non-integer number of periods is ≲ 1%: tolerance 2%.
TEST(Contacts, SlidingDiscReachesRollingWithoutSlipping) {
  constexpr double tolerance_relative = 0.02;
  auto params = collision_parameters();
  params.cohesion_number = 1.0;  // supplies the normal load f0
  const double big = 400.0, small = 0.5, v0 = 0.05;
  const double overlap = params.cohesion_number / params.normal_stiffness;
  auto particles = make_particles(
      {{1000.0, 1000.0, 0.0, 0.0, 0.0, big}, {1000.0, 1000.0 + big + small - overlap, v0, 0.0, 0.0, small}});
  ShearCell cell(params, std::move(particles), make_box(3000.0, 3000.0));
  cell.set_barostat(false);
  // Deceleration μ f0/m ≈ 0.64 d/t_i²: sliding stops after ≈ (1/3) v0 / 0.64 ≈ 0.03 t_i.
  const auto half_time_unit = static_cast<std::int64_t>(0.5 / cell.time_step());
  cell.run(half_time_unit);
  const auto& p = cell.particles();
  double mean_speed = 0.0, mean_slip = 0.0;
  for (std::int64_t s = 0; s < half_time_unit; ++s) {
    cell.step();
    mean_speed += std::hypot(p.vx[1], p.vy[1]) / static_cast<double>(half_time_unit);
    // Contact-point velocity v + ωR (ω < 0 rolls to +x on top): zero on average when rolling.
    mean_slip += (p.vx[1] + p.omega[1] * small) / static_cast<double>(half_time_unit);
  }
  EXPECT_NEAR(mean_speed, 2.0 * v0 / 3.0, tolerance_relative * 2.0 * v0 / 3.0);
  EXPECT_NEAR(mean_slip, 0.0, tolerance_relative * v0);
}

// Two adhesive grains at rest settle where k_n δ = f0. The dashpot damps the oscillation on
// 1/(ζω0) ≈ 0.03 t_i, so after 5 t_i it is e^-150 smaller: only round-off (≈1e-12 relative) remains.
TEST(Contacts, AdhesiveGrainsRestAtOverlapF0OverKn) {
  constexpr double tolerance_relative = 1e-8;
  auto params = collision_parameters();
  params.cohesion_number = 5.0;
  const double ra = 0.45, rb = 0.55;
  auto particles =
      make_particles({{5.0, 5.0, 0.0, 0.0, 0.0, ra}, {5.0 + ra + rb - 1e-4, 5.0, 0.0, 0.0, 0.0, rb}});
  ShearCell cell(params, std::move(particles), make_box(20.0, 20.0));
  cell.set_barostat(false);
  cell.run(static_cast<std::int64_t>(5.0 / cell.time_step()));  // ≈ 200 damping times
  const auto& p = cell.particles();
  const double overlap = ra + rb - (p.x[1] - p.x[0]);
  const double expected = params.cohesion_number / params.normal_stiffness;
  EXPECT_NEAR(overlap, expected, tolerance_relative * expected);
}

// Adhesion range (issue 11's sensitivity option): with r_a > 0 two adhesive grains apart by less than
// r_a attract with f0 and end at the same rest overlap f0/k_n as touching ones; with r_a = 0, or apart
// by more than r_a, nothing acts and they stay exactly where they are. Same damping-time argument and
// tolerance as AdhesiveGrainsRestAtOverlapF0OverKn.
TEST(Contacts, AdhesionRangeDrawsGrainsIntoContactOnlyWithinIt) {
  constexpr double tolerance_relative = 1e-8;
  const double ra = 0.45, rb = 0.55, range = 0.05;
  auto run = [&](double adhesion_range, double gap) {
    auto params = collision_parameters();
    params.cohesion_number = 5.0;
    params.adhesion_range = adhesion_range;
    auto particles =
        make_particles({{5.0, 5.0, 0.0, 0.0, 0.0, ra}, {5.0 + ra + rb + gap, 5.0, 0.0, 0.0, 0.0, rb}});
    ShearCell cell(params, std::move(particles), make_box(20.0, 20.0));
    cell.set_barostat(false);
    cell.run(static_cast<std::int64_t>(5.0 / cell.time_step()));
    const auto& p = cell.particles();
    return ra + rb - (p.x[1] - p.x[0]);  // overlap δ
  };
  const double rest_overlap = 5.0 / ShearCellParameters{}.normal_stiffness;
  EXPECT_NEAR(run(range, 0.5 * range), rest_overlap, tolerance_relative * rest_overlap);
  // Untouched grains keep their positions exactly; the overlap recomputed from them (x ≈ 6 d) carries
  // a few ulp of 6, ~1e-15.
  constexpr double position_round_off = 1e-14;
  EXPECT_NEAR(run(0.0, 0.5 * range), -0.5 * range, position_round_off);    // the paper's law: no force apart
  EXPECT_NEAR(run(range, 2.0 * range), -2.0 * range, position_round_off);  // beyond the range: no force
}

// The three Coulomb caps on a sliding contact (|f_trial| far above any cap), each from its definition
// (contact_law.hpp): elastic μ k_n δ, total μ max(f_n, 0) with f_n = k_n δ + η δ̇ − f0, damped (LAMMPS's
// granular pair) μ |k_n δ + η δ̇| with η = 2ζ√(m_eff k_n). Apart, within the adhesion range, only −f0
// acts and the tangential stretch is forgotten. Pure functions: exact up to round-off.
TEST(Contacts, CoulombCapsFollowTheirDefinitions) {
  constexpr double round_off = 1e-12;
  LinearSpringDashpot law;
  law.damping_ratio = restitution_to_damping_ratio(0.5);
  law.adhesion = 2.0;
  law.adhesion_range = 0.05;
  const ContactKinematics contact{1e-3, 0.2, 5.0, 0.4};  // δ, δ̇ (approaching), sliding speed, m_eff
  const double eta = 2.0 * law.damping_ratio * std::sqrt(contact.effective_mass * law.normal_stiffness);
  const double elastic = law.normal_stiffness * contact.overlap;
  const double dt = 1e-3;
  auto sliding_force = [&](FrictionCap cap) {
    law.friction_cap = cap;
    double stretch = 0.0;
    return -contact_force(law, contact, stretch, dt).tangential;  // opposes the sliding
  };
  EXPECT_NEAR(sliding_force(FrictionCap::elastic), law.friction * elastic, round_off);
  EXPECT_NEAR(sliding_force(FrictionCap::total),
              law.friction * std::max(elastic + eta * contact.approach_velocity - law.adhesion, 0.0),
              round_off);
  EXPECT_NEAR(sliding_force(FrictionCap::damped),
              law.friction * std::abs(elastic + eta * contact.approach_velocity), round_off);
  EXPECT_GT(sliding_force(FrictionCap::damped), sliding_force(FrictionCap::elastic));  // approaching: δ̇ > 0

  const ContactKinematics apart{-0.02, 0.2, 5.0, 0.4};
  for (FrictionCap cap : {FrictionCap::elastic, FrictionCap::total, FrictionCap::damped}) {
    law.friction_cap = cap;
    double stretch = 0.3;
    const auto f = contact_force(law, apart, stretch, dt);
    EXPECT_EQ(f.normal, -law.adhesion);
    EXPECT_EQ(f.tangential, 0.0);
    EXPECT_EQ(stretch, 0.0);
  }
}

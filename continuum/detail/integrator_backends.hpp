#pragma once
// Internal: constructors of the integrator back ends, called by make_time_integrator.
#include <memory>

#include "continuum/time_integrator.hpp"

namespace granmix::continuum::detail {

std::unique_ptr<TimeIntegrator> make_petsc_integrator(const TransportProblem& problem,
                                                      const IntegratorSettings& settings,
                                                      std::span<const double> initial_field, MPI_Comm communicator);
std::unique_ptr<TimeIntegrator> make_sundials_integrator(const TransportProblem& problem,
                                                         const IntegratorSettings& settings,
                                                         std::span<const double> initial_field);

}  // namespace granmix::continuum::detail

# granmix::continuum — finite-volume advection–diffusion of the red concentration (DESIGN.md §3).
granmix_add_library(continuum INTERFACE)
target_link_libraries(granmix_continuum INTERFACE granmix::closure)

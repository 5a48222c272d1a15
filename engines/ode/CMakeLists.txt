# The ODE 0.16 (double precision) backend. Only ode_world.h is public and it includes no ODE header.
kpmp_add_library(kpmp_engine_ode kpmp::engine_ode
  SOURCES
    ode_world.cpp
    ode_plan.cpp
  PUBLIC_LIBS
    kpmp::core
  PRIVATE_LIBS
    PkgConfig::ODE
)

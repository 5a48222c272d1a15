# The Bullet backend. Only these sources include Bullet headers; the float64 package's cflags
# (-DBT_USE_DOUBLE_PRECISION) reach them through the PRIVATE link to PkgConfig::BULLET64 and no
# other target (the public header bullet_world.h includes no Bullet header).
kpmp_add_library(kpmp_engine_bullet kpmp::engine_bullet
  SOURCES
    bullet_world.cpp
    bullet_build.cpp
    motor_block_solver.cpp
  PUBLIC_LIBS
    kpmp::core
  PRIVATE_LIBS
    PkgConfig::BULLET64
)

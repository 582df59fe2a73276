# Sources of the motion component, relative to this folder, and the components it uses.
set(COMPONENT_SOURCES
  soft_motion_profile.cpp
  jerk_profile.cpp
  motion_limits.cpp
  screw_path.cpp
  profile_limits.cpp
  motion.cpp
  motion_sequence.cpp
)
set(COMPONENT_DEPS geometry)

# OMPL 1.5's package file sets variables only, with absolute paths to its Boost libraries and a
# bare "ode" among them. armplan links OMPL through this imported target instead, created the
# same way when armplan is built and when a consumer finds an installed (static) armplan, so
# no path of the build machine ends up in the exported targets.
if(NOT TARGET armplan::ompl)
  find_library(ARMPLAN_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} NO_DEFAULT_PATH)
  if(NOT ARMPLAN_OMPL_LIBRARY)
    find_library(ARMPLAN_OMPL_LIBRARY NAMES ompl REQUIRED)
  endif()
  add_library(armplan::ompl UNKNOWN IMPORTED)
  set_target_properties(armplan::ompl PROPERTIES
    IMPORTED_LOCATION "${ARMPLAN_OMPL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}")
endif()

# TinyXML (the parser urdfdom uses, which armplan's URDF loader reads for line numbers) ships no
# CMake package. armplan links it through this imported target, created the same way when
# armplan is built and when a consumer finds an installed (static) armplan, so no path of the
# build machine ends up in the exported targets.
if(NOT TARGET armplan::tinyxml)
  find_library(ARMPLAN_TINYXML_LIBRARY NAMES tinyxml REQUIRED)
  add_library(armplan::tinyxml UNKNOWN IMPORTED)
  set_target_properties(armplan::tinyxml PROPERTIES IMPORTED_LOCATION "${ARMPLAN_TINYXML_LIBRARY}")
endif()

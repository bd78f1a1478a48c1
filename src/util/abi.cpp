// The run-time check of the Eigen layout contract between a program and the library.
#include "armplan/abi.hpp"

namespace armplan {

namespace {
#define ARMPLAN_TYPE_LAYOUT_(T) TypeLayout{#T, sizeof(::armplan::T), alignof(::armplan::T)},
const TypeLayout kLayouts[] = {ARMPLAN_PUBLIC_TYPES(ARMPLAN_TYPE_LAYOUT_)};
#undef ARMPLAN_TYPE_LAYOUT_
}  // namespace

std::span<const TypeLayout> libraryTypeLayouts() {
  return kLayouts;
}

const char* libraryVersion() {
  return ARMPLAN_VERSION_STRING;
}

}  // namespace armplan

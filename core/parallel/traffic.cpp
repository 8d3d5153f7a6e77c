#include "parallel/traffic.hpp"

namespace cortexflow::parallel {

namespace {
Traffic counts; // touched by the calling (funneled) thread only
} // namespace

Traffic& traffic() {
  return counts;
}

void reset_traffic() {
  counts = Traffic{};
}

} // namespace cortexflow::parallel

// Stand-in: see bench_shim/messages.hpp.
#pragma once
#include "bench_shim/messages.hpp"

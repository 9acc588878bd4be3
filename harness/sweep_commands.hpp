// The CLI entry points of the sweep/report/guard commands (harness/cli.cpp dispatches to them):
//   hydrobench sweep ...            harness/sweep.cpp
//   hydrobench report DIR           harness/report.cpp
//   hydrobench check RESULTS ...    harness/check.cpp
//   hydrobench baseline update ...  harness/check.cpp
#pragma once
#include "harness/check.hpp"
#include "harness/report.hpp"
#include "harness/sweep.hpp"

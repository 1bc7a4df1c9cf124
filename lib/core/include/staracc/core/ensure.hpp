// SPDX-License-Identifier: Apache-2.0
#pragma once
// A broken invariant is a bug, not an error to handle: it aborts with the place and
// the condition. Bad input from outside never reaches this; it is returned as a Result.

#include <cstdio>
#include <cstdlib>

#define STARACC_ENSURE(condition, message)                                                       \
  do {                                                                                           \
    if (!(condition)) {                                                                          \
      std::fprintf(stderr, "%s:%d: invariant broken: %s (%s)\n", __FILE__, __LINE__, #condition, \
                   message);                                                                     \
      std::abort();                                                                              \
    }                                                                                            \
  } while (false)

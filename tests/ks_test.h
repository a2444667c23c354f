/* ks_test.h — tiny assertion helpers for kinsolve's tests.  Each check
 * prints the measured value next to the expected one. */
#ifndef KS_TEST_H
#define KS_TEST_H

#include <math.h>
#include <stdio.h>

static int ks_test_failures = 0;

#define KS_CHECK(cond, ...)                                                    \
  do {                                                                         \
    if (!(cond)) {                                                             \
      ks_test_failures++;                                                      \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                     \
      fprintf(stderr, __VA_ARGS__);                                            \
      fputc('\n', stderr);                                                     \
    }                                                                          \
  } while (0)

/* |got - want| <= tol, printed either way. */
#define KS_CHECK_CLOSE(what, got, want, tol)                                   \
  do {                                                                         \
    double g_ = (got), w_ = (want), t_ = (tol);                                \
    int ok_ = isfinite(g_) && fabs(g_ - w_) <= t_;                             \
    printf("%s %s: got %.15g want %.15g |diff| %.3g tol %.3g\n",               \
           ok_ ? "ok  " : "FAIL", what, g_, w_, fabs(g_ - w_), t_);            \
    if (!ok_) ks_test_failures++;                                              \
  } while (0)

#define KS_TEST_DONE()                                                         \
  do {                                                                         \
    printf("%s\n", ks_test_failures ? "FAILED" : "PASSED");                    \
    return ks_test_failures ? 1 : 0;                                           \
  } while (0)

#endif

/* install_example.c — a program built against an installed kinsolve, with
 * pkg-config or find_package(kinsolve); prints the Sonine steady temperature
 * of the default model.  With KS_EXAMPLE_FULL it also calls the output layer
 * (libkinsolve) so that the full package's link line is exercised. */
#include <kinsolve/ks_sonine.h>
#ifdef KS_EXAMPLE_FULL
#include <kinsolve/ks_io.h>
#endif
#include <stdio.h>

int main(void) {
#ifdef KS_EXAMPLE_FULL
  if (!(ks_wall_seconds() >= 0.0)) return 1;
#endif
  ks_model m = ks_model_default();
  ks_sonine *s = NULL;
  if (ks_sonine_create(&m, &s) != KS_OK) return 1;
  ks_sonine_steady st;
  if (ks_sonine_steady_state(s, &st) != KS_OK) return 1;
  printf("%.12g\n", st.T_st);
  ks_sonine_free(&s);
  return s == NULL ? 0 : 1;
}

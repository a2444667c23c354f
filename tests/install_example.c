/* install_example.c — a program built against an installed libkinsolve via
 * pkg-config; prints the Sonine steady temperature of the default model. */
#include <kinsolve/ks_sonine.h>
#include <stdio.h>

int main(void) {
  ks_model m = ks_model_default();
  ks_sonine *s = NULL;
  if (ks_sonine_create(&m, &s) != KS_OK) return 1;
  ks_sonine_steady st;
  ks_sonine_steady_state(s, &st);
  printf("%.12g\n", st.T_st);
  ks_sonine_free(&s);
  return s == NULL ? 0 : 1;
}

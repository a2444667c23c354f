/* solver.c — placeholder until the module lands. */
typedef int ks_solver_placeholder;

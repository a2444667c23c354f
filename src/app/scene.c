/* scene.c — scene definitions: defaults, the built-in paper figures
 * (Figs. 1-4 of the paper and the default scene) and a strict key = value
 * parser that reports FILE:LINE with the valid range. */
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_solver.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum { K_INT, K_LONG, K_U64, K_DOUBLE, K_STRING, K_BITS, K_FIGURE, K_STATE, K_RANGE, K_BOOL, K_SYM } kind;

typedef struct {
  const char *name;
  kind k;
  double lo, hi;
  int lo_open;
  size_t off;
  const char *help;
  const char *const *words; /* K_BITS: word i sets bit 1 << i */
} key_def;

static const char *const module_words[] = {"solver", "sonine", "dsmc", NULL};
static const char *const obs_words[] = {"a2", "a3", "snapshots", "hist", NULL};
static const char *const closure_words[] = {"hydro", "a2zero", "kinetic", NULL};

#define OFF(f) offsetof(ks_scene, f)
static const key_def keys[] = {
    {"name", K_STRING, 0, 63, 0, OFF(name), "scene name (letters, digits, _ - .)", NULL},
    {"dim", K_INT, 2, 3, 0, OFF(model.dim), "dimension d", NULL},
    {"alpha", K_DOUBLE, 0, 1, 1, OFF(model.alpha), "coefficient of normal restitution", NULL},
    {"ge", K_DOUBLE, 0, KS_GE_MAX, 1, OFF(model.ge), "Enskog factor g_e", NULL},
    {"state", K_STATE, 0, 1e8, 1, OFF(states),
     "initial state 'INIT T0' (repeatable, up to 16): INIT = gauss | square | bigauss:TX,TY; 0 < T0 <= 1e8", NULL},
    {"tmax", K_DOUBLE, 0, 1e6, 1, OFF(tmax), "end time in l/Delta", NULL},
    {"nout", K_INT, 2, 100000, 0, OFF(nout), "number of output times (uniform in t, from 0)", NULL},
    {"modules", K_BITS, 0, 0, 0, OFF(modules), "modules to run: any of solver, sonine, dsmc", module_words},
    {"observables", K_BITS, 0, 0, 0, OFF(observables),
     "outputs beyond T(t): any of a2, a3, snapshots, hist (or 'none')", obs_words},
    {"sonine.closures", K_BITS, 0, 0, 0, OFF(closures),
     "Sonine T(t) curves: any of hydro (abar2), a2zero, kinetic (a2(t) from 3.17)", closure_words},
    {"solver.grid", K_INT, KS_SOLVER_GRID_MIN, KS_SOLVER_GRID_MAX, 0, OFF(grid), "grid points per axis N", NULL},
    {"solver.L", K_DOUBLE, 0, 100, 0, OFF(L), "half-width L of the velocity box [-L, L)^d (0 = ks_solver_default_L)", NULL},
    {"solver.rtol", K_DOUBLE, KS_SOLVER_RTOL_MIN, KS_SOLVER_RTOL_MAX, 0, OFF(rtol), "CVODE relative tolerance", NULL},
    {"solver.symmetry", K_SYM, 0, 0, 0, OFF(symmetry),
     "collision symmetry: auto (the initial state's group), none, reflect, full", NULL},
    {"solver.atol", K_DOUBLE, KS_SOLVER_ATOL_MIN, KS_SOLVER_ATOL_MAX, 0, OFF(atol), "CVODE absolute tolerance (phi / max phi0)", NULL},
    {"threads", K_INT, 0, 256, 0, OFF(threads), "threads (0 = all cores)", NULL},
    {"dsmc.particles", K_LONG, KS_DSMC_PARTICLES_MIN, KS_DSMC_PARTICLES_MAX, 0, OFF(particles), "DSMC particles per trajectory N", NULL},
    {"dsmc.runs", K_LONG, KS_DSMC_RUNS_MIN, KS_DSMC_RUNS_MAX, 0, OFF(runs), "DSMC trajectories R", NULL},
    {"dsmc.seed", K_U64, 0, 9007199254740992.0, 0, OFF(seed), "DSMC seed", NULL},
    {"dsmc.hist_bins", K_INT, 0, 10000, 0, OFF(hist_bins), "bins of the |c| histograms (with observables = hist)", NULL},
    {"dsmc.data", K_STRING, 0, KS_SCENE_PATH_MAX - 1, 0, OFF(dsmc_data),
     "folder of stored DSMC results (dsmc_<label>.tsv) to use instead of running DSMC", NULL},
    {"figure", K_FIGURE, 0, 0, 0, OFF(figure), "none | temperature (T(t), Figs. 2-3) | a2_delta (a2 vs Delta*, Figs. 1, 4)", NULL},
    {"figure.logy", K_BOOL, 0, 1, 0, OFF(logy), "logarithmic y axis (0 or 1)", NULL},
    {"figure.xrange", K_RANGE, -1e9, 1e9, 0, OFF(xrange), "x range LO:HI (equal = automatic)", NULL},
    {"figure.yrange", K_RANGE, -1e9, 1e9, 0, OFF(yrange), "y range LO:HI (equal = automatic)", NULL},
    {"figure.translate_sonine", K_BOOL, 0, 1, 0, OFF(translate_sonine),
     "also draw the Sonine curve shifted onto the simulated steady point (Fig. 4)", NULL},
    {"compare.sigma", K_DOUBLE, 0, 100, 1, OFF(sigma), "pass threshold in standard errors", NULL},
    {"compare.finite_n_T", K_DOUBLE, 0, 100, 0, OFF(finite_n_T),
     "allowance c |T|/N for the O(1/N) bias of DSMC's T (0: none)", NULL},
    {"compare.finite_n_a2", K_DOUBLE, 0, 100, 0, OFF(finite_n_a2),
     "allowance c/N for the O(1/N) bias of DSMC's a2 (0: none)", NULL},
    {"out", K_STRING, 0, KS_SCENE_PATH_MAX - 1, 0, OFF(out), "output folder", NULL},
};
#define NKEYS ((int)(sizeof keys / sizeof keys[0]))

void ks_scene_defaults(ks_scene *sc) {
  memset(sc, 0, sizeof *sc);
  snprintf(sc->name, sizeof sc->name, "scene");
  sc->model = ks_model_default();
  sc->tmax = 4.0;
  sc->nout = 41;
  sc->modules = KS_SCENE_SOLVER | KS_SCENE_SONINE;
  sc->observables = KS_OBS_A2;
  sc->closures = KS_SONINE_HYDRO_BIT;
  sc->grid = 64;
  sc->L = 0.0;
  sc->rtol = 1e-8;
  sc->atol = 1e-12;
  sc->threads = 0;
  sc->particles = 1000;
  sc->runs = 5000;
  sc->seed = 1;
  sc->hist_bins = 60;
  sc->figure = KS_FIG_TEMPERATURE;
  sc->logy = 0;
  sc->sigma = 3.0;
  sc->finite_n_T = 2.0;
  sc->finite_n_a2 = 1.0;
  snprintf(sc->out, sizeof sc->out, "out");
}

/* ---- strict value parsing ----------------------------------------------- */

static int parse_double(const char *s, double *v) {
  char *end;
  errno = 0;
  *v = strtod(s, &end);
  return end != s && *end == '\0' && isfinite(*v) && errno != ERANGE;
}

static int in_range(const key_def *k, double v) {
  return (k->lo_open ? v > k->lo : v >= k->lo) && v <= k->hi;
}

static void range_msg(const key_def *k, char *buf, size_t len) {
  switch (k->k) {
  case K_BITS: {
    int off = snprintf(buf, len, "a comma-separated list of:");
    for (int i = 0; k->words[i] && off < (int)len; i++)
      off += snprintf(buf + off, len - off, "%s %s", i ? "," : "", k->words[i]);
    break;
  }
  case K_FIGURE: snprintf(buf, len, "none, temperature, a2_delta"); break;
  case K_SYM: snprintf(buf, len, "auto, none, reflect, full"); break;
  case K_STRING: snprintf(buf, len, "1 to %g characters", k->hi); break;
  case K_STATE:
    snprintf(buf, len, "'INIT T0' with INIT one of gauss, square, bigauss:TX,TY and 0 < T0 <= 1e8");
    break;
  case K_RANGE: snprintf(buf, len, "LO:HI with LO <= HI, finite"); break;
  case K_BOOL: snprintf(buf, len, "0 or 1"); break;
  default:
    snprintf(buf, len, "%.6g %s %s <= %.6g%s", k->lo, k->lo_open ? "<" : "<=", k->name, k->hi,
             (k->k == K_DOUBLE) ? "" : ", an integer");
  }
}

static char *trim(char *s) {
  while (*s == ' ' || *s == '\t') s++;
  char *e = s + strlen(s);
  while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) *--e = '\0';
  return s;
}

/* Returns 1 if value is valid for the key and stores it; 0 otherwise
 * (with detail in why, or empty for the generic range message). */
static int set_value(ks_scene *sc, const key_def *k, char *val, char *why, size_t wlen) {
  char *base = (char *)sc;
  double v;
  why[0] = '\0';
  switch (k->k) {
  case K_INT:
  case K_LONG:
  case K_U64:
    if (!parse_double(val, &v) || v != floor(v) || !in_range(k, v))
      return 0;
    if (k->k == K_INT) *(int *)(base + k->off) = (int)v;
    else if (k->k == K_LONG) *(long *)(base + k->off) = (long)v;
    else *(uint64_t *)(base + k->off) = (uint64_t)v;
    return 1;
  case K_DOUBLE:
    if (!parse_double(val, &v) || !in_range(k, v)) return 0;
    *(double *)(base + k->off) = v;
    return 1;
  case K_BOOL:
    if (strcmp(val, "0") && strcmp(val, "1")) return 0;
    *(int *)(base + k->off) = val[0] == '1';
    return 1;
  case K_STRING: {
    size_t n = strlen(val);
    if (n == 0 || n > (size_t)k->hi) return 0;
    if (strpbrk(val, "\n#")) { /* (--set) the scene text could not hold it */
      snprintf(why, wlen, "line breaks and '#' are not allowed");
      return 0;
    }
    if (strcmp(k->name, "name") == 0)
      for (size_t i = 0; i < n; i++)
        if (!(isalnum((unsigned char)val[i]) || strchr("_-.", val[i]))) return 0;
    memcpy(base + k->off, val, n + 1);
    return 1;
  }
  case K_SYM:
    return ks_symmetry_parse(val, &sc->symmetry) == KS_OK;
  case K_FIGURE:
    if (!strcmp(val, "none")) sc->figure = KS_FIG_NONE;
    else if (!strcmp(val, "temperature")) sc->figure = KS_FIG_TEMPERATURE;
    else if (!strcmp(val, "a2_delta")) sc->figure = KS_FIG_A2_DELTA;
    else return 0;
    return 1;
  case K_RANGE: {
    char *colon = strchr(val, ':');
    double lo, hi;
    if (!colon) return 0;
    *colon = '\0';
    if (!parse_double(trim(val), &lo) || !parse_double(trim(colon + 1), &hi) || lo > hi) return 0;
    double *r = (double *)(base + k->off);
    r[0] = lo;
    r[1] = hi;
    return 1;
  }
  case K_BITS: {
    unsigned bits = 0;
    if (strcmp(val, "none") == 0) {
      if (k->words == module_words) return 0;
      *(unsigned *)(base + k->off) = 0;
      return 1;
    }
    char *save = NULL;
    for (char *tok = strtok_r(val, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      tok = trim(tok);
      int found = -1;
      for (int i = 0; k->words[i]; i++)
        if (!strcmp(tok, k->words[i])) found = i;
      if (found < 0) {
        snprintf(why, wlen, "unknown word '%s'", tok);
        return 0;
      }
      bits |= 1u << found;
    }
    if (!bits) return 0;
    *(unsigned *)(base + k->off) = bits;
    return 1;
  }
  case K_STATE: {
    if (sc->n_states >= KS_SCENE_MAX_STATES) {
      snprintf(why, wlen, "more than %d states", KS_SCENE_MAX_STATES);
      return 0;
    }
    char *sp = strpbrk(val, " \t");
    if (!sp) return 0;
    *sp = '\0';
    char *t0 = trim(sp + 1);
    ks_scene_state *st = &sc->states[sc->n_states];
    char m[128];
    if (strlen(val) >= sizeof st->init_spec ||
        ks_init_parse(val, sc->model.dim, &st->init, m, sizeof m) != KS_OK ||
        st->init.kind == KS_INIT_FILE) {
      snprintf(why, wlen, "initial state '%s' is not valid", val);
      return 0;
    }
    if (!parse_double(t0, &v) || !in_range(k, v)) {
      snprintf(why, wlen, "T0 '%s' is not a number in 0 < T0 <= 1e8", t0);
      return 0;
    }
    snprintf(st->init_spec, sizeof st->init_spec, "%s", val);
    st->T0 = v;
    sc->n_states++;
    return 1;
  }
  }
  return 0;
}

static int find_key(const char *key) {
  for (int i = 0; i < NKEYS; i++)
    if (!strcmp(key, keys[i].name)) return i;
  return -1;
}

/* Applies one key to r; on error writes "PREFIX key 'k': ..." into msg. */
static int apply_key(ks_scene *r, const char *key, const char *value, const char *prefix, char *msg,
                     size_t msglen) {
  int ki = find_key(key);
  if (ki < 0) {
    snprintf(msg, msglen, "%sunknown key '%s' (see the key list, ks_scene_keys_help)", prefix, key);
    return KS_EINVAL;
  }
  const key_def *k = &keys[ki];
  if (!strcmp(key, "dim") && r->n_states > 0) {
    snprintf(msg, msglen, "%skey 'dim' must come before the first 'state'", prefix);
    return KS_EINVAL;
  }
  char val[2048], why[160], range[256];
  if (strlen(value) >= sizeof val) {
    snprintf(msg, msglen, "%skey '%s': value too long", prefix, key);
    return KS_EINVAL;
  }
  strcpy(val, value);
  if (!set_value(r, k, val, why, sizeof why)) {
    range_msg(k, range, sizeof range);
    snprintf(msg, msglen, "%skey '%s': value '%s' is not valid%s%s%s; valid: %s", prefix, key, value,
             why[0] ? " (" : "", why, why[0] ? ")" : "", range);
    return KS_EINVAL;
  }
  return KS_OK;
}

int ks_scene_check(const ks_scene *sc, char *msg, size_t msglen) {
  char m[KS_MSG_MAX];
  ks_grid g = {sc->model.dim, sc->grid, sc->L > 0 ? sc->L : ks_solver_default_L(sc->model.dim, sc->grid)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.rtol = sc->rtol;
  so.atol = sc->atol;
  if ((sc->modules & KS_SCENE_SOLVER) && ks_solver_options_check(&g, &sc->model, &so, m, sizeof m)) {
    snprintf(msg, msglen, "solver: %s", m);
    return KS_EINVAL;
  }
  if ((sc->modules & KS_SCENE_DSMC) && !sc->dsmc_data[0]) {
    ks_dsmc_options o = ks_dsmc_options_default();
    o.model = sc->model;
    o.particles = sc->particles;
    o.runs = sc->runs;
    o.tmax = sc->tmax;
    o.nout = sc->nout - 1;
    o.hist_bins = (sc->observables & KS_OBS_HIST) ? sc->hist_bins : 0;
    for (int k = 0; k < sc->n_states; k++) {
      o.init = sc->states[k].init;
      o.T0 = sc->states[k].T0;
      if (ks_dsmc_options_check(&o, m, sizeof m)) {
        snprintf(msg, msglen, "dsmc: %s", m);
        return KS_EINVAL;
      }
    }
  }
  return KS_OK;
}

int ks_scene_parse(const char *text, const char *origin, ks_scene *sc, char *msg, size_t msglen) {
  if (!text || !sc) return KS_EINVAL;
  if (!origin) origin = "scene";
  ks_scene r;
  ks_scene_defaults(&r);
  char seen[NKEYS];
  memset(seen, 0, sizeof seen);
  int line = 0;
  const char *p = text;
  char buf[2048], prefix[KS_SCENE_PATH_MAX + 32];
  while (*p) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    line++;
    if (n >= sizeof buf) {
      snprintf(msg, msglen, "%s:%d: line longer than %zu characters", origin, line, sizeof buf - 1);
      return KS_EINVAL;
    }
    memcpy(buf, p, n);
    buf[n] = '\0';
    p = e ? e + 1 : p + n;
    char *hash = strchr(buf, '#');
    if (hash) *hash = '\0';
    char *s = trim(buf);
    if (!*s) continue;
    char *eq = strchr(s, '=');
    if (!eq) {
      snprintf(msg, msglen, "%s:%d: expected 'key = value', got '%s'", origin, line, s);
      return KS_EINVAL;
    }
    *eq = '\0';
    char *key = trim(s), *val = trim(eq + 1);
    snprintf(prefix, sizeof prefix, "%s:%d: ", origin, line);
    int ki = find_key(key);
    if (ki >= 0 && seen[ki] && keys[ki].k != K_STATE) {
      snprintf(msg, msglen, "%skey '%s' given twice", prefix, key);
      return KS_EINVAL;
    }
    if (ki >= 0) seen[ki] = 1;
    int rc = apply_key(&r, key, val, prefix, msg, msglen);
    if (rc) return rc;
  }
  if (r.n_states == 0) {
    snprintf(msg, msglen, "%s: no 'state' line: a scene needs at least one initial state", origin);
    return KS_EINVAL;
  }
  char m[KS_MSG_MAX];
  if (ks_scene_check(&r, m, sizeof m)) {
    snprintf(msg, msglen, "%s: %s", origin, m);
    return KS_EINVAL;
  }
  *sc = r;
  return KS_OK;
}

int ks_scene_set(ks_scene *sc, const char *assignment, int *states_reset, char *msg, size_t msglen) {
  if (!sc || !assignment) return KS_EINVAL;
  char buf[2048];
  if (strlen(assignment) >= sizeof buf) return KS_EINVAL;
  strcpy(buf, assignment);
  char *eq = strchr(buf, '=');
  if (!eq) {
    snprintf(msg, msglen, "override '%s': expected KEY=VALUE", assignment);
    return KS_EINVAL;
  }
  *eq = '\0';
  char *key = trim(buf), *val = trim(eq + 1);
  ks_scene r = *sc;
  if (!strcmp(key, "state") && states_reset && !*states_reset) {
    r.n_states = 0;
    *states_reset = 1;
  }
  if (!strcmp(key, "dim")) r.n_states = 0; /* re-added below for the new dimension */
  int rc = apply_key(&r, key, val, "override: ", msg, msglen);
  if (!rc && !strcmp(key, "dim")) { /* states re-parsed for the new dimension */
    for (int i = 0; i < sc->n_states && !rc; i++) {
      char st[128];
      snprintf(st, sizeof st, "%s %.17g", sc->states[i].init_spec, sc->states[i].T0);
      rc = apply_key(&r, "state", st, "override: ", msg, msglen);
    }
  }
  if (!rc) *sc = r;
  return rc;
}

int ks_scene_parse_file(const char *path, ks_scene *sc, char *msg, size_t msglen) {
  FILE *fp = fopen(path, "r");
  if (!fp) {
    snprintf(msg, msglen, "%s: cannot open the scene file", path);
    return KS_EIO;
  }
  char *text = NULL;
  size_t cap = 0, len = 0;
  char chunk[4096];
  size_t n;
  int rc = KS_OK;
  while ((n = fread(chunk, 1, sizeof chunk, fp)) > 0) {
    if (len + n + 1 > cap) {
      cap = 2 * (len + n + 1);
      if (cap > (1u << 20)) {
        rc = KS_EINVAL;
        break;
      }
      char *t = realloc(text, cap);
      if (!t) {
        rc = KS_ENOMEM;
        break;
      }
      text = t;
    }
    memcpy(text + len, chunk, n);
    len += n;
  }
  fclose(fp);
  if (!rc && !text) rc = KS_EINVAL;
  if (rc) {
    snprintf(msg, msglen, "%s: %s", path, rc == KS_EINVAL ? "empty or larger than 1 MiB" : "out of memory");
    free(text);
    return rc;
  }
  text[len] = '\0';
  if (memchr(text, '\0', len)) {
    free(text);
    snprintf(msg, msglen, "%s: not a text file", path);
    return KS_EINVAL;
  }
  rc = ks_scene_parse(text, path, sc, msg, msglen);
  free(text);
  return rc;
}

/* ---- formatting --------------------------------------------------------- */

static int fmt_bits(char *buf, size_t len, unsigned bits, const char *const *words) {
  int off = 0;
  if (!bits) return snprintf(buf, len, "none");
  for (int i = 0; words[i]; i++)
    if (bits & (1u << i)) off += snprintf(buf + off, len > (size_t)off ? len - off : 0, "%s%s", off ? ", " : "", words[i]);
  return off;
}

int ks_scene_format(const ks_scene *sc, char *buf, size_t len) {
  char mods[64], obs[64], clo[64];
  fmt_bits(mods, sizeof mods, sc->modules, module_words);
  fmt_bits(obs, sizeof obs, sc->observables, obs_words);
  fmt_bits(clo, sizeof clo, sc->closures, closure_words);
  static const char *const fig[] = {"none", "temperature", "a2_delta"};
  int off = snprintf(buf, len,
                     "name = %s\ndim = %d\nalpha = %.17g\nge = %.17g\n", sc->name, sc->model.dim,
                     sc->model.alpha, sc->model.ge);
  for (int i = 0; i < sc->n_states; i++)
    off += snprintf(len > (size_t)off ? buf + off : NULL, len > (size_t)off ? len - off : 0, "state = %s %.17g\n",
                    sc->states[i].init_spec, sc->states[i].T0);
  off += snprintf(len > (size_t)off ? buf + off : NULL, len > (size_t)off ? len - off : 0,
                  "tmax = %.17g\nnout = %d\nmodules = %s\nobservables = %s\nsonine.closures = %s\n"
                  "solver.grid = %d\nsolver.L = %.17g\nsolver.rtol = %.17g\nsolver.symmetry = %s\n"
                  "solver.atol = %.17g\n"
                  "threads = %d\ndsmc.particles = %ld\ndsmc.runs = %ld\ndsmc.seed = %llu\n"
                  "dsmc.hist_bins = %d\n%s%s%sfigure = %s\nfigure.logy = %d\n"
                  "figure.xrange = %.17g:%.17g\nfigure.yrange = %.17g:%.17g\n"
                  "figure.translate_sonine = %d\ncompare.sigma = %.17g\n"
                  "compare.finite_n_T = %.17g\ncompare.finite_n_a2 = %.17g\nout = %s\n",
                  sc->tmax, sc->nout, mods, obs, clo, sc->grid, sc->L, sc->rtol, ks_symmetry_name(sc->symmetry), sc->atol,
                  sc->threads, sc->particles, sc->runs, (unsigned long long)sc->seed,
                  sc->hist_bins, sc->dsmc_data[0] ? "dsmc.data = " : "", sc->dsmc_data,
                  sc->dsmc_data[0] ? "\n" : "", fig[sc->figure], sc->logy, sc->xrange[0], sc->xrange[1],
                  sc->yrange[0], sc->yrange[1], sc->translate_sonine, sc->sigma, sc->finite_n_T,
                  sc->finite_n_a2, sc->out);
  return off;
}

const char *ks_scene_keys_help(void) {
  static const char text[] =
      "Scene keys (one 'key = value' per line, '#' comments):\n"
      "  name                    scene name (letters, digits, _ - .)            default: scene\n"
      "  dim                     dimension, 2 or 3 (before any 'state')         default: 2\n"
      "  alpha                   restitution, 0 < alpha <= 1                    default: 0.8\n"
      "  ge                      Enskog factor, 0 < ge <= 1e6                   default: 1\n"
      "  state                   'INIT T0', repeatable (1..16): INIT = gauss | square |\n"
      "                          bigauss:TX,TY; 0 < T0 <= 1e8                   required\n"
      "  tmax                    end time in l/Delta, 0 < tmax <= 1e6           default: 4\n"
      "  nout                    output times (uniform from t = 0), 2..100000   default: 41\n"
      "  modules                 any of solver, sonine, dsmc                    default: solver, sonine\n"
      "  observables             beyond T(t): any of a2, a3, snapshots, hist, or none   default: a2\n"
      "  sonine.closures         any of hydro, a2zero, kinetic                  default: hydro\n"
      "  solver.grid             grid points per axis, 8..512                   default: 64\n"
      "  solver.L                box half-width L of [-L, L)^d, 0..100; 0 = the\n"
      "                          solver's rule 2 + 0.7 sqrt(N) (2D), 1.28 sqrt(N) (3D)   default: 0\n"
      "  solver.rtol             1e-14..1e-2                                    default: 1e-8\n"
      "  solver.symmetry         auto | none | reflect | full                  default: auto\n"
      "  solver.atol             1e-18..1e-2                                    default: 1e-12\n"
      "  threads                 0 (all cores) .. 256                           default: 0\n"
      "  dsmc.particles          2..1e7                                         default: 1000\n"
      "  dsmc.runs               2..1e9                                         default: 5000\n"
      "  dsmc.seed               0..2^53                                        default: 1\n"
      "  dsmc.hist_bins          0..10000                                       default: 60\n"
      "  dsmc.data               folder with stored dsmc_<state>.tsv files, used instead of\n"
      "                          running DSMC when set (must match the scene)   default: unset\n"
      "  figure                  none | temperature | a2_delta                  default: temperature\n"
      "  figure.logy             0 | 1                                          default: 0\n"
      "  figure.xrange           LO:HI (equal: automatic)                       default: 0:0\n"
      "  figure.yrange           LO:HI (equal: automatic)                       default: 0:0\n"
      "  figure.translate_sonine 0 | 1 (Fig. 4's shifted Sonine curve)          default: 0\n"
      "  compare.sigma           pass threshold in standard errors, 0 < s <= 100  default: 3\n"
      "  compare.finite_n_T      allowance c |T|/N for DSMC's O(1/N) bias of T, 0..100  default: 2\n"
      "  compare.finite_n_a2     allowance c/N for DSMC's O(1/N) bias of a2, 0..100   default: 1\n"
      "  out                     output folder                                  default: out\n";
  return text;
}

/* ---- built-in scenes ---------------------------------------------------- */

static const char *const builtin_names[] = {"default", "fig1", "fig2", "fig3", "fig4", NULL};

static const char *const builtin_text[] = {
    /* default: paper Fig. 2 states with the solver and the Sonine theory */
    "name = default\nalpha = 0.8\nstate = gauss 200\nstate = gauss 10\n"
    "modules = solver, sonine\nobservables = a2\ntmax = 6\nnout = 121\nfigure = temperature\n"
    "figure.logy = 1\nout = out\n",
    /* Fig. 1: Sonine trajectories and the solver's exact kinetic curve, alpha = 0.9 */
    "name = fig1\nalpha = 0.9\n"
    "state = gauss 1000\nstate = square 1000\nstate = bigauss:1.5,0.5 1000\n"
    "state = gauss 20\nstate = square 20\nstate = bigauss:1.5,0.5 20\n"
    "modules = solver, sonine\nobservables = a2\ntmax = 12\nnout = 241\nfigure = a2_delta\n"
    "out = out/fig1\n",
    /* Fig. 2: T(t), alpha = 0.8, T0 = 200 and 10 */
    "name = fig2\nalpha = 0.8\nstate = gauss 200\nstate = gauss 10\n"
    "modules = solver, sonine, dsmc\nobservables = a2\ntmax = 4\nnout = 41\nfigure = temperature\n"
    "figure.logy = 1\nout = out/fig2\n",
    /* Fig. 3: zoom on T0 = 10 with the a2 = 0 theory */
    "name = fig3\nalpha = 0.8\nstate = gauss 10\nmodules = solver, sonine, dsmc\n"
    "sonine.closures = hydro, a2zero\nobservables = a2\ntmax = 4\nnout = 41\n"
    "figure = temperature\nfigure.xrange = 1.5:4\nfigure.yrange = 19.5:21.5\nout = out/fig3\n",
    /* Fig. 4: a2 against Delta*, alpha = 0.9, Gaussian and square starts */
    "name = fig4\nalpha = 0.9\nstate = gauss 1000\nstate = square 1000\nstate = gauss 20\n"
    "state = square 20\nmodules = solver, sonine, dsmc\nobservables = a2\ntmax = 10\nnout = 101\n"
    "figure = a2_delta\nfigure.translate_sonine = 1\nfigure.yrange = -0.1:0.02\nout = out/fig4\n",
};

const char *const *ks_scene_builtin_names(void) { return builtin_names; }

int ks_scene_builtin(const char *name, ks_scene *sc) {
  for (int i = 0; builtin_names[i]; i++)
    if (!strcmp(name, builtin_names[i])) {
      char msg[256];
      return ks_scene_parse(builtin_text[i], builtin_names[i], sc, msg, sizeof msg);
    }
  return KS_EINVAL;
}

/* sonine.c — placeholder until the module lands. */
typedef int ks_sonine_placeholder;

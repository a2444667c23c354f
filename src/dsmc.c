/* dsmc.c — placeholder until the module lands. */
typedef int ks_dsmc_placeholder;

/* collision.c — placeholder until the module lands. */
typedef int ks_collision_placeholder;

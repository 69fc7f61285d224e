/*
 * gt_commands.h - gridtrace subcommands other than render. Each takes the
 * whole command line (argv[0] the program, argv[1] the subcommand name,
 * options after it) and returns the process exit status (GT_EXIT_*).
 *
 *   gridtrace preview SCENE.nff -o OUT.png [--size WxH] [--ambient A] [--quiet]
 *   gridtrace crosscheck SCENE.nff [--size WxH] [--json] [--diff OUT.png]
 */
#ifndef GT_COMMANDS_H
#define GT_COMMANDS_H

int gt_cmd_preview(int argc, char **argv);
int gt_cmd_crosscheck(int argc, char **argv);

#endif

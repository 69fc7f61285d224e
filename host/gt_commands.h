/*
 * gt_commands.h - gridtrace subcommands other than render. Each takes the
 * whole command line (argv[0] the program, argv[1] the subcommand name,
 * options after it) and returns the process exit status (GT_EXIT_*,
 * gt_errors.h). Their options: host/gt_options.c.
 *
 *   gridtrace preview SCENE.nff -o OUT.png [--size WxH] [--ambient A] [--quiet]
 *   gridtrace crosscheck SCENE.nff [--size WxH] [--json] [--diff OUT.png]
 *   gridtrace array --array NxN --transport pty [--qemu] [--fault-rate P --seed S]
 *   gridtrace nodes --port P0,P1,... [--baud B] [--timeout S]
 */
#ifndef GT_COMMANDS_H
#define GT_COMMANDS_H

#include <stddef.h>

int gt_cmd_preview(int argc, char **argv);
int gt_cmd_crosscheck(int argc, char **argv);
int gt_cmd_array(int argc, char **argv);
int gt_cmd_nodes(int argc, char **argv);

/* 1 if an executable file 'name' is on PATH. */
int gt_on_path(const char *name);
/* The node program for --transport native or qemu (the name in transport)
 * into prog, and its argv prefix (NULL-terminated, up to 5 entries) into
 * argv_out. GT_OK, or GT_EFAIL with the message in err. */
int gt_node_program(const char *transport, char *prog, size_t cap, const char **argv_out, char *err,
                    size_t errcap);

#endif

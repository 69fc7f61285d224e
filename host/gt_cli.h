/*
 * gt_cli.h - the command line of the gridtrace tool, to Unix conventions.
 *
 * Each command has one option table (gt_options.c): the options, the
 * value each takes and its --help text. getopt_long reads the command
 * line through it, --help prints it, and tests/integration/test_cli.sh
 * checks it against the man page (docs/gridtrace.1), so the three cannot
 * drift apart. Every command answers --help and --version on stdout with
 * exit status 0; a wrong option or value is one line on stderr naming it,
 * and exit status 2.
 */
#ifndef GT_CLI_H
#define GT_CLI_H

#include <getopt.h>
#include <stddef.h>
#include <stdio.h>

/* What gt_cli_next returns for each option: its short letter, or one of
 * these for a long-only option. One key per spelling, shared by the
 * commands that take the option. */
enum {
  GT_OPT_OUTPUT = 'o',
  GT_OPT_HELP = 'h',
  GT_OPT_VERSION = 256,
  /* render */
  GT_OPT_ARRAY,
  GT_OPT_SIZE,
  GT_OPT_STATS,
  GT_OPT_HEATMAP,
  GT_OPT_REFERENCE,
  GT_OPT_NODE_RAM,
  GT_OPT_TRANSPORT,
  GT_OPT_PORT,
  GT_OPT_BAUD,
  GT_OPT_DEVICE,
  GT_OPT_LINE_TIMEOUT,
  GT_OPT_TRACE_HOST,
  GT_OPT_MAILBOX,
  GT_OPT_MAX_DEPTH,
  GT_OPT_AMBIENT,
  GT_OPT_VIEW,
  GT_OPT_UP,
  GT_OPT_FOV,
  GT_OPT_ACCEL,
  GT_OPT_SCHEDULE,
  GT_OPT_SEED,
  GT_OPT_FREEZE_NODE,
  GT_OPT_THREADS,
  GT_OPT_TIMING,
  GT_OPT_QUANTUM,
  GT_OPT_TIMELINE,
  GT_OPT_HEATMAP_OF,
  GT_OPT_QUIET,
  GT_OPT_SAMPLE_COUNT, /* --samples (GT_OPT_SAMPLES is the firmware's switch) */
  GT_OPT_SAMPLER,
  GT_OPT_FILTER,
  GT_OPT_APERTURE, /* --aperture, --focal-length, --focus (GT_OPT_DOF is the firmware's) */
  GT_OPT_FOCAL_LENGTH,
  GT_OPT_FOCUS,
  /* analyze */
  GT_OPT_TOPOLOGY,
  GT_OPT_SCENE,
  GT_OPT_N,
  GT_OPT_RAYS,
  GT_OPT_EYE_DISTANCE,
  GT_OPT_CSV,
  GT_OPT_PLOT,
  GT_OPT_VERIFY,
  /* crosscheck */
  GT_OPT_JSON,
  GT_OPT_DIFF,
  /* array, nodes */
  GT_OPT_QEMU,
  GT_OPT_FAULT_RATE,
  GT_OPT_TIMEOUT,
};

typedef struct {
  const char *name;  /* the long name, without "--" */
  int key;           /* GT_OPT_*: a letter also makes "-<letter>" a spelling */
  const char *value; /* what the value looks like in --help ("WxH"); NULL: a flag */
  const char *help;  /* the --help text; '\n' starts another line */
} gt_cli_option;

typedef struct {
  const char *name;             /* "render" */
  const char *synopsis;         /* what follows "gridtrace render" in the usage line */
  const char *summary;          /* one line: what the command does */
  const gt_cli_option *options; /* ends with an entry whose name is NULL */
} gt_cli_command;

/* gt_cli_tool: the options of gridtrace itself, before any command (its
 * name is NULL). */
extern const gt_cli_command gt_cli_tool, gt_cli_render, gt_cli_analyze, gt_cli_preview,
    gt_cli_crosscheck, gt_cli_array, gt_cli_nodes;
/* Every command, in the order of gridtrace --help; ends with NULL. */
extern const gt_cli_command *const gt_cli_commands[];

/* The command called name, or NULL. */
const gt_cli_command *gt_cli_find(const char *name);

#define GT_CLI_MAX_OPTIONS 40

/* One pass over a command line. */
typedef struct {
  const gt_cli_command *cmd;
  int argc;
  char **argv;
  /* for the option gt_cli_next returned: */
  char opt[48];      /* as messages name it: "-o", or "--" and the whole long name */
  const char *value; /* its value; NULL for a flag, or when the value is missing */
  int status;        /* after GT_CLI_STOP: the exit status to end with */
  int operands_only; /* after "--" */
  struct option longopts[GT_CLI_MAX_OPTIONS + 1];
  char shortopts[2 * GT_CLI_MAX_OPTIONS + 4];
} gt_cli;

/* gt_cli_next's answers other than an option's key. */
enum {
  GT_CLI_END = 0,     /* no more arguments */
  GT_CLI_OPERAND = 1, /* an argument that is not an option: value is it */
  GT_CLI_STOP = -1,   /* end the command with exit status 'status' */
};

/* Start reading argv[2..argc) (argv[1] is the command's name; for
 * gt_cli_tool argv[1..argc)) against cmd's table. The arguments are read
 * in order and argv is not changed. */
void gt_cli_begin(gt_cli *c, const gt_cli_command *cmd, int argc, char **argv);

/* The next argument: an option's key (with c->opt and c->value set; a
 * required value that is missing leaves value NULL, for the command to
 * say what it expected), GT_CLI_OPERAND, or GT_CLI_END. --help and
 * --version print on stdout and give GT_CLI_STOP with status 0; an
 * unknown or ambiguous option, or a value given to a flag, prints one
 * line on stderr and gives GT_CLI_STOP with status 2. */
int gt_cli_next(gt_cli *c);

/* One line on stderr: "gridtrace CMD: <message> (try 'gridtrace CMD
 * --help')". Returns GT_EXIT_INPUT (2), for the command to exit with. */
int gt_cli_error(const gt_cli_command *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* What a command's take function is given for each option (key, with
 * c->opt and c->value) and operand (GT_CLI_OPERAND, c->value): 0 to go
 * on, or the exit status to end with (gt_cli_error's, for a bad value). */
typedef int (*gt_cli_take_fn)(gt_cli *c, int key, void *ctx);

/* What gt_cli_parse returns when the whole command line was taken and the
 * command should run; anything else is the exit status to end with (0
 * after --help or --version). */
#define GT_CLI_RUN (-2)

/* Read the whole command line of cmd (argv[1] its name), handing every
 * option and operand to take in order. */
int gt_cli_parse(const gt_cli_command *cmd, int argc, char **argv, gt_cli_take_fn take, void *ctx);

/* The usage of cmd (of the whole tool for gt_cli_tool), as --help prints it. */
void gt_cli_usage(const gt_cli_command *cmd, FILE *out);
/* What --version prints. */
void gt_cli_version(FILE *out);

/* gridtrace with an option where the command should be: --help,
 * --version, or the one-line error. Returns the exit status. */
int gt_cli_main_options(int argc, char **argv);

#endif

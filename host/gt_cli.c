/*
 * gt_cli.c - reading a command line through a command's option table
 * with getopt_long, --help, --version and the one-line errors (see
 * gt_cli.h).
 */
#define _GNU_SOURCE /* getopt_long */
#include "gt_cli.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "gt_config.h"
#include "gt_errors.h"
#include "gt_hostmsg.h"
#include "gt_node.h"

/* Help text column: options left, their help from here on. */
#define HELP_COLUMN 26

static int is_letter_key(int key) {
  return key > 0 && key < 256;
}

/* "gridtrace" or "gridtrace render": how messages and hints name it. */
static const char *command_name(const gt_cli_command *cmd, char *buf, size_t cap) {
  snprintf(buf, cap, "gridtrace%s%s", cmd->name ? " " : "", cmd->name ? cmd->name : "");
  return buf;
}

void gt_cli_begin(gt_cli *c, const gt_cli_command *cmd, int argc, char **argv) {
  memset(c, 0, sizeof *c);
  c->cmd = cmd;
  /* getopt_long sees argv[0] as the program: the command's name (or the
   * program's, for the tool's own options) */
  int skip = cmd->name ? 1 : 0;
  c->argc = argc - skip;
  c->argv = argv + skip;
  /* '-': every argument in order, operands as key 1, so nothing is
   * permuted; ':': a missing value is reported, not printed */
  size_t k = 0;
  c->shortopts[k++] = '-';
  c->shortopts[k++] = ':';
  int n = 0;
  for (const gt_cli_option *o = c->cmd->options; o->name && n < GT_CLI_MAX_OPTIONS; o++, n++) {
    c->longopts[n].name = o->name;
    c->longopts[n].has_arg = o->value ? required_argument : no_argument;
    c->longopts[n].flag = NULL;
    c->longopts[n].val = o->key;
    if (is_letter_key(o->key)) {
      c->shortopts[k++] = (char)o->key;
      if (o->value)
        c->shortopts[k++] = ':';
    }
  }
  c->shortopts[k] = 0;
  memset(&c->longopts[n], 0, sizeof c->longopts[n]);
  opterr = 0;
  optind = 0; /* glibc: start afresh (a command line may be read twice) */
}

static const gt_cli_option *option_by_key(const gt_cli_command *cmd, int key) {
  for (const gt_cli_option *o = cmd->options; o->name; o++)
    if (o->key == key)
      return o;
  return NULL;
}

/* The element of argv that getopt_long has just finished with. */
static const char *last_argument(const gt_cli *c) {
  int i = optind > 0 ? optind - 1 : 0;
  return i < c->argc ? c->argv[i] : "";
}

/* opt as messages name it: the short spelling if that is what was typed,
 * else the whole long name (not an abbreviation of it). */
static void name_option(gt_cli *c, const gt_cli_option *o, int typed_short) {
  if (typed_short)
    snprintf(c->opt, sizeof c->opt, "-%c", o->key);
  else
    snprintf(c->opt, sizeof c->opt, "--%s", o->name);
}

/* An argument getopt_long refused: say which, and why, on one line. */
static int refused(gt_cli *c) {
  const char *arg = last_argument(c);
  int is_long = !strncmp(arg, "--", 2);
  const gt_cli_option *o = optopt ? option_by_key(c->cmd, optopt) : NULL;
  if (o && is_long) {
    c->status = gt_cli_error(c->cmd, "option '--%s' takes no value", o->name);
  } else if (optopt && optopt < 256) {
    c->status = gt_cli_error(c->cmd, "unknown option '-%c'", optopt);
  } else {
    /* a long option: unknown, or the start of several names */
    const char *name = is_long ? arg + 2 : arg;
    int len = (int)strcspn(name, "=");
    char names[256] = "";
    size_t used = 0;
    unsigned matches = 0;
    for (const gt_cli_option *p = c->cmd->options; p->name; p++)
      if (len && !strncmp(p->name, name, (size_t)len)) {
        matches++;
        used += (size_t)snprintf(names + used, used < sizeof names ? sizeof names - used : 0,
                                 "%s--%s", used ? ", " : "", p->name);
      }
    if (matches > 1)
      c->status = gt_cli_error(c->cmd, "option '--%.*s' is ambiguous: %s", len, name, names);
    else
      c->status = gt_cli_error(c->cmd, "unknown option '%s%.*s'", is_long ? "--" : "", len, name);
  }
  return GT_CLI_STOP;
}

int gt_cli_next(gt_cli *c) {
  c->value = NULL;
  c->opt[0] = 0;
  if (c->operands_only) {
    if (optind >= c->argc)
      return GT_CLI_END;
    c->value = c->argv[optind++];
    return GT_CLI_OPERAND;
  }
  int longindex = -1;
  int key = getopt_long(c->argc, c->argv, c->shortopts, c->longopts, &longindex);
  if (key == -1) {
    /* the end, or "--": what follows is operands, even if it looks like
     * an option */
    c->operands_only = 1;
    return gt_cli_next(c);
  }
  if (key == 1) {
    c->value = optarg;
    return GT_CLI_OPERAND;
  }
  if (key == '?')
    return refused(c);
  int missing = key == ':';
  if (missing)
    key = optopt;
  const gt_cli_option *o = option_by_key(c->cmd, key);
  if (!o) /* not in the table: getopt_long cannot return it */
    return refused(c);
  name_option(c, o, missing ? strncmp(last_argument(c), "--", 2) != 0 : longindex < 0);
  c->value = missing ? NULL : optarg;
  if (key == GT_OPT_HELP || key == GT_OPT_VERSION) {
    if (key == GT_OPT_HELP)
      gt_cli_usage(c->cmd, stdout);
    else
      gt_cli_version(stdout);
    c->status = fflush(stdout) == 0 ? GT_EXIT_OK : GT_EXIT_FAIL;
    return GT_CLI_STOP;
  }
  return key;
}

int gt_cli_error(const gt_cli_command *cmd, const char *fmt, ...) {
  char name[64];
  va_list ap;
  command_name(cmd, name, sizeof name);
  fprintf(stderr, "%s: ", name);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fprintf(stderr, " (try '%s --help')\n", name);
  return GT_EXIT_INPUT;
}

/* "  -o, --output OUT.png" or "      --array NxN|NxNxN", then the help
 * from HELP_COLUMN on (on the next line if the option is too wide), each
 * line of it indented the same. */
static void print_option(const gt_cli_option *o, FILE *out) {
  char left[96];
  if (is_letter_key(o->key))
    snprintf(left, sizeof left, "  -%c, --%s%s%s", o->key, o->name, o->value ? " " : "",
             o->value ? o->value : "");
  else
    snprintf(left, sizeof left, "      --%s%s%s", o->name, o->value ? " " : "",
             o->value ? o->value : "");
  int width = (int)strlen(left);
  fputs(left, out);
  if (width + 2 > HELP_COLUMN) {
    fputc('\n', out);
    width = 0;
  }
  for (const char *h = o->help; *h;) {
    size_t len = strcspn(h, "\n");
    fprintf(out, "%*s%.*s\n", HELP_COLUMN - width, "", (int)len, h);
    width = 0;
    h += len;
    if (*h)
      h++;
  }
}

static void print_tool_usage(FILE *out) {
  fputs("usage: gridtrace COMMAND [options]\n"
        "       gridtrace --help | --version\n"
        "\ncommands:\n",
        out);
  for (const gt_cli_command *const *k = gt_cli_commands; *k; k++)
    fprintf(out, "  gridtrace %s %s\n      %s\n", (*k)->name, (*k)->synopsis, (*k)->summary);
  fputs("\noptions:\n", out);
  for (const gt_cli_option *o = gt_cli_tool.options; o->name; o++)
    print_option(o, out);
  fputs("\n'gridtrace COMMAND --help' lists the options of a command.\n"
        "Exit status: 0 success, 1 failure, 2 invalid input (an option, a value, a scene),\n"
        "3 out of memory (a node's share of the scene does not fit, or the host's).\n"
        "The manual: man gridtrace (in the source tree: man -l docs/gridtrace.1).\n",
        out);
}

void gt_cli_usage(const gt_cli_command *cmd, FILE *out) {
  if (!cmd->name) {
    print_tool_usage(out);
    return;
  }
  fprintf(out, "usage: gridtrace %s %s\n%s\n\noptions:\n", cmd->name, cmd->synopsis, cmd->summary);
  for (const gt_cli_option *o = cmd->options; o->name; o++)
    print_option(o, out);
  fputs("\nExit status: 0 success, 1 failure, 2 invalid input, 3 out of memory (gridtrace(1)).\n",
        out);
}

void gt_cli_version(FILE *out) {
  fprintf(out, "gridtrace %s\nhost protocol %u, node firmware %u.%u, %s build\n", GT_VERSION,
          GT_PROTOCOL_VERSION, GT_FIRMWARE_MAJOR, GT_FIRMWARE_MINOR,
          GT_REFERENCE ? "double-precision reference" : "fixed-point");
}

const gt_cli_command *gt_cli_find(const char *name) {
  for (const gt_cli_command *const *k = gt_cli_commands; *k; k++)
    if (!strcmp((*k)->name, name))
      return *k;
  return NULL;
}

int gt_cli_parse(const gt_cli_command *cmd, int argc, char **argv, gt_cli_take_fn take, void *ctx) {
  gt_cli c;
  int key;
  gt_cli_begin(&c, cmd, argc, argv);
  while ((key = gt_cli_next(&c)) != GT_CLI_END) {
    if (key == GT_CLI_STOP)
      return c.status;
    int rc = take(&c, key, ctx);
    if (rc != 0)
      return rc;
  }
  return GT_CLI_RUN;
}

/* The tool's own options take nothing: --help and --version stop first. */
static int take_tool_argument(gt_cli *c, int key, void *ctx) {
  (void)ctx;
  if (key == GT_CLI_OPERAND)
    return gt_cli_error(c->cmd, "'%s': the command comes first: gridtrace COMMAND [options]",
                        c->value);
  return gt_cli_error(c->cmd, "%s: not an option of gridtrace itself", c->opt);
}

int gt_cli_main_options(int argc, char **argv) {
  int rc = gt_cli_parse(&gt_cli_tool, argc, argv, take_tool_argument, NULL);
  return rc == GT_CLI_RUN ? gt_cli_error(&gt_cli_tool, "no command given") : rc;
}

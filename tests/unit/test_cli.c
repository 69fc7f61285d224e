/*
 * test_cli.c - the option tables of the gridtrace commands (host/gt_cli.h)
 * and the exit statuses of host/gt_errors.h.
 *
 * With --list it prints every option of every table instead, one
 * "COMMAND OPTION VALUE SHORT" a line (COMMAND "-" for the tool itself,
 * VALUE 1 if the option takes one, SHORT its letter or "-"), for
 * tests/integration/test_cli.sh to check against the tool itself, its
 * --help and the man page.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gt_cli.h"
#include "gt_errors.h"
#include "gt_hostmsg.h"
#include "gt_node.h"
#include "gt_test.h"

static const gt_cli_command *const *all_tables(void) {
  static const gt_cli_command *all[16];
  size_t n = 0;
  all[n++] = &gt_cli_tool;
  for (const gt_cli_command *const *k = gt_cli_commands; *k && n + 1 < 16; k++)
    all[n++] = *k;
  all[n] = NULL;
  return all;
}

static void tables_are_well_formed(void) {
  for (const gt_cli_command *const *k = all_tables(); *k; k++) {
    const gt_cli_command *cmd = *k;
    const char *cn = cmd->name ? cmd->name : "gridtrace";
    int n = 0, help = 0, version = 0;
    GT_CHECK(cmd->synopsis && *cmd->synopsis, "%s: no synopsis", cn);
    GT_CHECK(!cmd->name || (cmd->summary && *cmd->summary), "%s: no summary", cn);
    for (const gt_cli_option *o = cmd->options; o->name; o++, n++) {
      GT_CHECK(*o->name && o->name[0] != '-' && !strchr(o->name, '=') && !strchr(o->name, ' '),
               "%s: option name '%s'", cn, o->name);
      GT_CHECK(o->help && *o->help, "%s --%s: no help text", cn, o->name);
      GT_CHECK(!o->value || *o->value, "%s --%s: empty value placeholder", cn, o->name);
      GT_CHECK(o->key == GT_OPT_OUTPUT || o->key == GT_OPT_HELP || o->key >= 256,
               "%s --%s: short letter '%c' is not -o or -h", cn, o->name, o->key);
      for (const gt_cli_option *p = cmd->options; p < o; p++) {
        GT_CHECK(strcmp(p->name, o->name), "%s: --%s twice", cn, o->name);
        GT_CHECK(p->key != o->key, "%s: --%s and --%s share a key", cn, p->name, o->name);
      }
      help += o->key == GT_OPT_HELP;
      version += o->key == GT_OPT_VERSION;
    }
    GT_CHECK(n > 0 && n <= GT_CLI_MAX_OPTIONS, "%s: %d options", cn, n);
    GT_CHECK(help == 1 && version == 1, "%s: --help %d times, --version %d times", cn, help,
             version);
  }
}

static void commands_are_found_by_name(void) {
  for (const gt_cli_command *const *k = gt_cli_commands; *k; k++)
    GT_CHECK(gt_cli_find((*k)->name) == *k, "gt_cli_find(\"%s\")", (*k)->name);
  GT_CHECK(gt_cli_find("render") == &gt_cli_render, "render");
  GT_CHECK(gt_cli_find("rend") == NULL && gt_cli_find("") == NULL, "a prefix is no command");
}

/* What gt_cli_usage prints for cmd, in a malloc'd string. */
static char *usage_of(const gt_cli_command *cmd) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f)
    return NULL;
  gt_cli_usage(cmd, f);
  fclose(f);
  return text;
}

/* "--name" in text as a whole word */
static int mentions(const char *text, const char *dashed) {
  size_t n = strlen(dashed);
  for (const char *p = strstr(text, dashed); p; p = strstr(p + 1, dashed)) {
    char next = p[n];
    if (!(next == '-' || (next >= 'a' && next <= 'z')) && (p == text || p[-1] != '-'))
      return 1;
  }
  return 0;
}

static void help_lists_every_option(void) {
  for (const gt_cli_command *const *k = all_tables(); *k; k++) {
    char *text = usage_of(*k);
    GT_CHECK(text, "open_memstream");
    int ok = 1;
    char want[64] = "", missing[64] = "";
    for (const gt_cli_option *o = (*k)->options; o->name && ok; o++) {
      snprintf(want, sizeof want, "--%s", o->name);
      ok = mentions(text, want);
      if (ok && o->key < 256) {
        snprintf(want, sizeof want, "-%c, --%s", o->key, o->name);
        ok = strstr(text, want) != NULL;
      }
      if (!ok)
        snprintf(missing, sizeof missing, "%s", want);
    }
    if ((*k)->name && ok) {
      snprintf(want, sizeof want, "usage: gridtrace %s ", (*k)->name);
      ok = strncmp(text, want, strlen(want)) == 0;
      if (!ok)
        snprintf(missing, sizeof missing, "%s", want);
    }
    free(text);
    GT_CHECK(ok, "%s --help lacks '%s'", (*k)->name ? (*k)->name : "gridtrace", missing);
  }
}

static void tool_help_lists_every_command(void) {
  char *text = usage_of(&gt_cli_tool);
  GT_CHECK(text, "open_memstream");
  const char *missing = NULL;
  char want[64];
  for (const gt_cli_command *const *k = gt_cli_commands; *k && !missing; k++) {
    snprintf(want, sizeof want, "gridtrace %s %s", (*k)->name, (*k)->synopsis);
    if (!strstr(text, want) || !strstr(text, (*k)->summary))
      missing = (*k)->name;
  }
  free(text);
  GT_CHECK(!missing, "gridtrace --help lacks %s", missing);
}

static void version_is_the_firmware_version(void) {
  char want[32], first[64];
  snprintf(want, sizeof want, "%u.%u", GT_FIRMWARE_MAJOR, GT_FIRMWARE_MINOR);
  GT_CHECK(!strcmp(GT_VERSION, want), "GT_VERSION \"%s\", firmware %s", GT_VERSION, want);
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  GT_CHECK(f, "open_memstream");
  gt_cli_version(f);
  fclose(f);
  snprintf(first, sizeof first, "gridtrace %s\n", GT_VERSION);
  int ok = !strncmp(text, first, strlen(first)) && strstr(text, "host protocol 1,");
  free(text);
  GT_CHECK(ok, "--version does not start 'gridtrace %s' or lacks the protocol", GT_VERSION);
}

/* ---- reading command lines */

typedef struct {
  char seen[16][48];
  const char *values[16];
  int n;
} recorder;

static int record(gt_cli *c, int key, void *ctx) {
  recorder *r = ctx;
  if (r->n < 16) {
    if (key == GT_CLI_OPERAND)
      snprintf(r->seen[r->n], sizeof r->seen[r->n], "operand");
    else
      snprintf(r->seen[r->n], sizeof r->seen[r->n], "%s", c->opt);
    r->values[r->n] = c->value;
    r->n++;
  }
  return 0;
}

static int parse(recorder *r, int argc, char **argv) {
  memset(r, 0, sizeof *r);
  return gt_cli_parse(&gt_cli_render, argc, argv, record, r);
}

static void arguments_in_order_with_their_values(void) {
  char *argv[] = {"gridtrace", "render", "--size",      "8x8", "scene.nff", "-o",
                  "a.png",     "--qui",  "--array=2x2", "--",  "--odd.nff", NULL};
  recorder r;
  int rc = parse(&r, 11, argv);
  GT_CHECK(rc == GT_CLI_RUN, "rc %d", rc);
  GT_CHECK(r.n == 6, "%d arguments", r.n);
  const char *want[] = {"--size", "operand", "-o", "--quiet", "--array", "operand"};
  const char *vals[] = {"8x8", "scene.nff", "a.png", NULL, "2x2", "--odd.nff"};
  for (int i = 0; i < 6; i++) {
    GT_CHECK(!strcmp(r.seen[i], want[i]), "argument %d is '%s', not '%s'", i, r.seen[i], want[i]);
    GT_CHECK((!vals[i] && !r.values[i]) ||
                 (vals[i] && r.values[i] && !strcmp(vals[i], r.values[i])),
             "argument %d: value '%s'", i, r.values[i] ? r.values[i] : "(none)");
  }
  /* argv stays as it was: --reference hands it on to the other build */
  GT_CHECK(!strcmp(argv[4], "scene.nff") && !strcmp(argv[9], "--"), "argv was permuted");
}

static void a_missing_value_is_left_to_the_command(void) {
  char *argv[] = {"gridtrace", "render", "scene.nff", "--output", NULL};
  recorder r;
  int rc = parse(&r, 4, argv);
  GT_CHECK(rc == GT_CLI_RUN && r.n == 2, "rc %d, %d arguments", rc, r.n);
  GT_CHECK(!strcmp(r.seen[1], "--output") && r.values[1] == NULL, "'%s' value %p", r.seen[1],
           (const void *)r.values[1]);
  char *argv2[] = {"gridtrace", "render", "-o", NULL};
  rc = parse(&r, 3, argv2);
  GT_CHECK(rc == GT_CLI_RUN && r.n == 1 && !strcmp(r.seen[0], "-o") && !r.values[0],
           "-o at the end: rc %d, %d arguments", rc, r.n);
}

static void a_command_line_can_be_read_twice(void) {
  char *argv[] = {"gridtrace", "render", "--size", "8x8", "x.nff", NULL};
  recorder r;
  for (int pass = 0; pass < 2; pass++) {
    int rc = parse(&r, 5, argv);
    GT_CHECK(rc == GT_CLI_RUN && r.n == 2 && !strcmp(r.seen[0], "--size"),
             "pass %d: rc %d, %d arguments", pass, rc, r.n);
  }
}

static void exit_statuses(void) {
  GT_CHECK(gt_exit_status(GT_OK) == 0, "GT_OK");
  GT_CHECK(gt_exit_status(GT_EFAIL) == 1, "GT_EFAIL");
  GT_CHECK(gt_exit_status(GT_EINVAL) == 2, "GT_EINVAL");
  GT_CHECK(gt_exit_status(GT_ENOMEM) == 3, "GT_ENOMEM");
  GT_CHECK(gt_exit_status(GT_ESHORT) == 1 && gt_exit_status(GT_EFULL) == 1 &&
               gt_exit_status(GT_ESTATE) == 1,
           "other codes are failures");
  GT_CHECK(GT_EXIT_OK == 0 && GT_EXIT_FAIL == 1 && GT_EXIT_INPUT == 2 && GT_EXIT_MEMORY == 3,
           "GT_EXIT_* as gridtrace(1) documents them");
}

static void list_options(void) {
  for (const gt_cli_command *const *k = all_tables(); *k; k++)
    for (const gt_cli_option *o = (*k)->options; o->name; o++)
      printf("%s %s %d %c\n", (*k)->name ? (*k)->name : "-", o->name, o->value != NULL,
             o->key < 256 ? o->key : '-');
}

int main(int argc, char **argv) {
  if (argc == 2 && !strcmp(argv[1], "--list")) {
    list_options();
    return 0;
  }
  GT_RUN(tables_are_well_formed);
  GT_RUN(commands_are_found_by_name);
  GT_RUN(help_lists_every_option);
  GT_RUN(tool_help_lists_every_command);
  GT_RUN(version_is_the_firmware_version);
  GT_RUN(arguments_in_order_with_their_values);
  GT_RUN(a_missing_value_is_left_to_the_command);
  GT_RUN(a_command_line_can_be_read_twice);
  GT_RUN(exit_statuses);
  GT_TEST_EXIT();
}

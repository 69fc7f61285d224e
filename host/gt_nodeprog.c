/*
 * gt_nodeprog.c - where the node program of the process transports is:
 * gridtrace-node (native) or m68k/gridtrace-node.elf under
 * qemu-m68k-static, next to the running gridtrace executable (a build
 * tree) or in ../lib/gridtrace from it (an installed copy), unless
 * GRIDTRACE_NODE_PROGRAM names another (such as the minimal 68000 image,
 * build/m68k-min/gridtrace-node-min.elf).
 */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "gt_commands.h"
#include "gt_errors.h"

/* 1 if an executable file 'name' is on PATH. */
int gt_on_path(const char *name) {
  const char *path = getenv("PATH");
  char buf[PATH_MAX];
  while (path && *path) {
    const char *end = strchr(path, ':');
    size_t len = end ? (size_t)(end - path) : strlen(path);
    if (len && len + strlen(name) + 2 < sizeof buf) {
      memcpy(buf, path, len);
      buf[len] = '/';
      strcpy(buf + len + 1, name);
      if (access(buf, X_OK) == 0)
        return 1;
    }
    path = end ? end + 1 : NULL;
  }
  return 0;
}

/* Where node programs are, relative to the directory of this executable:
 * beside it in a build tree (build/gridtrace-node, build/m68k/...), or in
 * PREFIX/lib/gridtrace after `make install` (the tool in PREFIX/bin). */
static const char *const node_program_dirs[] = {"", "../lib/gridtrace/"};

/* The first of node_program_dirs, beside this executable, that has file,
 * into prog. */
static int find_beside_tool(const char *transport, const char *file, int native, char *prog,
                            size_t cap, char *err, size_t errcap) {
  ssize_t n = readlink("/proc/self/exe", prog, cap - 64);
  if (n <= 0 || (size_t)n >= cap - 64) {
    snprintf(err, errcap, "cannot locate the node program");
    return GT_EFAIL;
  }
  prog[n] = 0;
  char *slash = strrchr(prog, '/');
  char *base = slash ? slash + 1 : prog;
  size_t room = cap - (size_t)(base - prog);
  char first[PATH_MAX] = "";
  for (size_t k = 0; k < sizeof node_program_dirs / sizeof *node_program_dirs; k++) {
    snprintf(base, room, "%s%s", node_program_dirs[k], file);
    if (access(prog, R_OK) == 0)
      return GT_OK;
    if (!k)
      snprintf(first, sizeof first, "%s", prog);
  }
  snprintf(err, errcap, "--transport %s: %s is missing (%s), and so is %s", transport, first,
           native ? "make all" : "make firmware", prog);
  return GT_EFAIL;
}

/* The node program for a process transport: the one GRIDTRACE_NODE_PROGRAM
 * names, else the first of node_program_dirs that has it. */
int gt_node_program(const char *transport, char *prog, size_t cap, const char **argv_out, char *err,
                    size_t errcap) {
  int native = !strcmp(transport, "native");
  const char *file = native ? "gridtrace-node" : "m68k/gridtrace-node.elf";
  const char *other = getenv("GRIDTRACE_NODE_PROGRAM");
  if (other && *other) {
    if (strlen(other) >= cap) {
      snprintf(err, errcap, "GRIDTRACE_NODE_PROGRAM is too long");
      return GT_EINVAL;
    }
    strcpy(prog, other);
    if (access(prog, R_OK) != 0) {
      snprintf(err, errcap, "--transport %s: GRIDTRACE_NODE_PROGRAM %s is missing", transport,
               prog);
      return GT_EFAIL;
    }
  } else {
    int rc = find_beside_tool(transport, file, native, prog, cap, err, errcap);
    if (rc != GT_OK)
      return rc;
  }
  if (native) {
    argv_out[0] = prog;
    argv_out[1] = NULL;
    return GT_OK;
  }
  if (!gt_on_path("qemu-m68k-static")) {
    snprintf(err, errcap,
             "--transport qemu needs qemu-m68k-static on PATH "
             "(Debian package qemu-user-static; make deps installs it)");
    return GT_EFAIL;
  }
  argv_out[0] = "qemu-m68k-static";
  argv_out[1] = "-cpu";
  argv_out[2] = "m68000";
  argv_out[3] = prog;
  argv_out[4] = NULL;
  return GT_OK;
}

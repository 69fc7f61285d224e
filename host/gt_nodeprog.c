/*
 * gt_nodeprog.c - where the node program of the process transports is:
 * build/gridtrace-node (native) or build/m68k/gridtrace-node.elf under
 * qemu-m68k-static, next to the running gridtrace executable, unless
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
#include "gt_render.h"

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

/* The node program for a process transport: next to this executable, or
 * the one GRIDTRACE_NODE_PROGRAM names. */
int gt_node_program(const char *transport, char *prog, size_t cap, const char **argv_out) {
  ssize_t n = readlink("/proc/self/exe", prog, cap - 64);
  if (n <= 0) {
    fprintf(stderr, "gridtrace: cannot locate the node program\n");
    return GT_EXIT_FAIL;
  }
  prog[n] = 0;
  char *slash = strrchr(prog, '/');
  char *base = slash ? slash + 1 : prog;
  if (!strcmp(transport, "native")) {
    strcpy(base, "gridtrace-node");
    argv_out[0] = prog;
    argv_out[1] = NULL;
  } else {
    strcpy(base, "m68k/gridtrace-node.elf");
    if (!gt_on_path("qemu-m68k-static")) {
      fprintf(stderr, "gridtrace: --transport qemu needs qemu-m68k-static on PATH "
                      "(Debian package qemu-user-static; make deps installs it)\n");
      return GT_EXIT_FAIL;
    }
    argv_out[0] = "qemu-m68k-static";
    argv_out[1] = "-cpu";
    argv_out[2] = "m68000";
    argv_out[3] = prog;
    argv_out[4] = NULL;
  }
  const char *other = getenv("GRIDTRACE_NODE_PROGRAM");
  if (other && *other) {
    if (strlen(other) >= cap) {
      fprintf(stderr, "gridtrace: GRIDTRACE_NODE_PROGRAM is too long\n");
      return GT_EXIT_FAIL;
    }
    strcpy(prog, other);
  }
  if (access(prog, R_OK) != 0) {
    fprintf(stderr, "gridtrace: --transport %s: %s is missing (%s)\n", transport, prog,
            !strcmp(transport, "native") ? "make all" : "make firmware");
    return GT_EXIT_FAIL;
  }
  return GT_EXIT_OK;
}

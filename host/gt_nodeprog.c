/*
 * gt_nodeprog.c - where the node program of the process transports is:
 * build/gridtrace-node (native) or build/m68k/gridtrace-node.elf under
 * qemu-m68k-static, next to the running gridtrace executable.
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

/* The node program for a process transport, next to this executable. */
int gt_node_program(const char *transport, char *prog, size_t cap, const char **argv_out, char *err,
                    size_t errcap) {
  ssize_t n = readlink("/proc/self/exe", prog, cap - 64);
  if (n <= 0) {
    snprintf(err, errcap, "cannot locate the node program");
    return GT_EFAIL;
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
  }
  if (access(prog, R_OK) != 0) {
    snprintf(err, errcap, "--transport %s: %s is missing (%s)", transport, prog,
             !strcmp(transport, "native") ? "make all" : "make firmware");
    return GT_EFAIL;
  }
  return GT_OK;
}

/*
 * replay_main.c - the corpus replay driver of `make test`: links with one
 * harness (tests/fuzz/fuzz_NAME.c) instead of libFuzzer, so the seeds and
 * every crash input found so far run as a regression test on machines
 * without clang. Each argument is a file or a directory (its regular
 * files, in name order); every input is run once.
 *
 * Prints "PASS fuzz_NAME_corpus (N inputs)"; an input that makes the
 * harness abort or fault prints "FAIL fuzz_NAME_corpus: crashed on FILE",
 * one that runs past REPLAY_TIMEOUT_S "... timed out (hangs) on FILE",
 * from a signal handler (a sanitizer build reports on its own and exits
 * non-zero, which tests/integration/test_fuzz_corpus.sh turns into a FAIL).
 */
#include <dirent.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "fuzz_util.h"

#ifndef FUZZ_NAME
#define FUZZ_NAME "unknown"
#endif

static char current[4096];

/* "FAIL fuzz_NAME_corpus: <what> FILE" from a signal handler: only
 * async-signal-safe calls */
static void say_failed(const char *what, size_t len) {
  static const char head[] = "FAIL fuzz_" FUZZ_NAME "_corpus: ";
  ssize_t r = write(1, head, sizeof head - 1);
  r = write(1, what, len);
  r = write(1, current, strlen(current));
  r = write(1, "\n", 1);
  (void)r;
}

static void on_crash(int sig) {
  static const char what[] = "crashed on ";
  say_failed(what, sizeof what - 1);
  signal(sig, SIG_DFL);
  raise(sig);
}

/* An input that runs this long hangs: libFuzzer's -timeout (run_fuzz.sh)
 * is 10 s on the fuzzing build; this one may be a sanitizer build, slower
 * several times over, and a hang is for ever either way. */
#ifndef REPLAY_TIMEOUT_S
#define REPLAY_TIMEOUT_S 60u
#endif

static void on_timeout(int sig) {
  static const char what[] = "timed out (hangs) on ";
  say_failed(what, sizeof what - 1);
  (void)sig;
  _exit(1);
}

static int run_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    printf("FAIL fuzz_%s_corpus: cannot open %s\n", FUZZ_NAME, path);
    return -1;
  }
  size_t cap = 4096, n = 0;
  uint8_t *buf = malloc(cap);
  size_t got;
  while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
    n += got;
    if (n == cap) {
      uint8_t *nb = realloc(buf, cap * 2);
      if (!nb) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = nb;
      cap *= 2;
    }
  }
  fclose(f);
  if (!buf) {
    printf("FAIL fuzz_%s_corpus: out of memory reading %s\n", FUZZ_NAME, path);
    return -1;
  }
  snprintf(current, sizeof current, "%s", path);
  /* an exact-size copy, as libFuzzer gives, so a sanitizer build sees any
   * read past the end of the input */
  uint8_t *exact = malloc(n ? n : 1);
  if (!exact) {
    free(buf);
    return -1;
  }
  memcpy(exact, buf, n);
  free(buf);
  alarm(REPLAY_TIMEOUT_S);
  LLVMFuzzerTestOneInput(exact, n);
  alarm(0);
  free(exact);
  return 0;
}

static int cmp_names(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Runs path (a file, or the files of a directory); returns inputs run or -1. */
static long run_path(const char *path) {
  struct stat st;
  if (stat(path, &st) != 0) {
    printf("FAIL fuzz_%s_corpus: no such file or directory: %s\n", FUZZ_NAME, path);
    return -1;
  }
  if (!S_ISDIR(st.st_mode))
    return run_file(path) == 0 ? 1 : -1;
  DIR *d = opendir(path);
  if (!d) {
    printf("FAIL fuzz_%s_corpus: cannot read directory %s\n", FUZZ_NAME, path);
    return -1;
  }
  char **names = NULL;
  size_t nn = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.')
      continue; /* ., .. and dot files such as .gitkeep */
    if (nn == cap) {
      cap = cap ? cap * 2 : 64;
      char **nb = realloc(names, cap * sizeof *names);
      if (!nb)
        break;
      names = nb;
    }
    names[nn] = malloc(strlen(path) + strlen(e->d_name) + 2);
    if (!names[nn])
      break;
    sprintf(names[nn], "%s/%s", path, e->d_name);
    nn++;
  }
  closedir(d);
  if (nn)
    qsort(names, nn, sizeof *names, cmp_names);
  long count = 0;
  for (size_t i = 0; i < nn; i++) {
    if (count >= 0 && stat(names[i], &st) == 0 && S_ISREG(st.st_mode))
      count = run_file(names[i]) == 0 ? count + 1 : -1;
    free(names[i]);
  }
  free(names);
  return count;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
    return 2;
  }
  /* name the input on a crash, unless a sanitizer runtime already
   * handles the signal (its report says more than ours) */
  static const int sigs[] = {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL};
  for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
    struct sigaction old;
    if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_DFL)
      signal(sigs[i], on_crash);
  }
  signal(SIGALRM, on_timeout);
  long total = 0;
  for (int i = 1; i < argc; i++) {
    long n = run_path(argv[i]);
    if (n < 0)
      return 1;
    total += n;
  }
  printf("PASS fuzz_%s_corpus (%ld inputs)\n", FUZZ_NAME, total);
  return 0;
}

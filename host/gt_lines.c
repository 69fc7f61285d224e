/*
 * gt_lines.c - host lines on serial ports (see gt_lines.h).
 *
 * Each port is opened non-blocking and put in raw mode (no echo, no line
 * editing, no CR/LF translation, 8 data bits, no parity, receiver on,
 * modem lines ignored): the link layer's frames are binary and the 0x00
 * delimiter must pass untouched. Writes are buffered and flushed as the
 * port accepts them, so a slow line never stalls the others.
 */
#define _DEFAULT_SOURCE
#include "gt_lines.h"
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>
#include "gt_bytes.h"
#include "gt_hostlink.h"
#include "gt_wire.h"

typedef struct {
  char path[256];
  int fd;
  uint8_t *out;
  size_t out_len, out_cap;
} serial_line;

typedef struct {
  gt_line_ops ops;
  serial_line *line;
  unsigned n;
  struct pollfd *pf;
  char err[512];
} serial_set;

static const struct {
  unsigned long baud;
  speed_t code;
} rates[] = {{1200, B1200},       {2400, B2400},      {4800, B4800},     {9600, B9600},
             {19200, B19200},     {38400, B38400},    {57600, B57600},   {115200, B115200},
             {230400, B230400},   {460800, B460800},  {921600, B921600}, {1000000, B1000000},
             {2000000, B2000000}, {4000000, B4000000}};

int gt_lines_baud_ok(unsigned long baud) {
  for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++)
    if (rates[i].baud == baud)
      return 1;
  return 0;
}

static speed_t baud_code(unsigned long baud) {
  for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++)
    if (rates[i].baud == baud)
      return rates[i].code;
  return B0;
}

unsigned gt_lines_count(const char *ports) {
  unsigned n = 1;
  for (const char *p = ports; *p; p++)
    n += *p == ',';
  return n;
}

static int s_write(void *ctx, unsigned i, const uint8_t *bytes, size_t n) {
  serial_set *s = ctx;
  serial_line *l = &s->line[i];
  if (gt_bytes_reserve(&l->out, &l->out_cap, l->out_len + n, 4096) != GT_OK) {
    snprintf(s->err, sizeof s->err, "out of memory");
    return GT_ENOMEM;
  }
  memcpy(l->out + l->out_len, bytes, n);
  l->out_len += n;
  return GT_OK;
}

static int flush_line(serial_set *s, serial_line *l) {
  while (l->out_len) {
    ssize_t w = write(l->fd, l->out, l->out_len);
    if (w < 0 && (errno == EAGAIN || errno == EINTR))
      return GT_OK;
    if (w <= 0) {
      snprintf(s->err, sizeof s->err, "%s: write failed: %s", l->path,
               w < 0 ? strerror(errno) : "nothing written");
      return GT_ESYS;
    }
    memmove(l->out, l->out + w, l->out_len - (size_t)w);
    l->out_len -= (size_t)w;
  }
  return GT_OK;
}

static int s_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  serial_set *s = ctx;
  for (unsigned i = 0; i < s->n; i++) {
    int rc = flush_line(s, &s->line[i]);
    if (rc < 0)
      return rc;
    s->pf[i].fd = s->line[i].fd;
    s->pf[i].events = (short)(POLLIN | (s->line[i].out_len ? POLLOUT : 0));
    s->pf[i].revents = 0;
  }
  int r = poll(s->pf, s->n, timeout_ms);
  if (r < 0) {
    if (errno == EINTR)
      return 0;
    snprintf(s->err, sizeof s->err, "poll: %s", strerror(errno));
    return GT_ESYS;
  }
  int chunks = 0;
  for (unsigned i = 0; i < s->n && r > 0; i++) {
    serial_line *l = &s->line[i];
    if (s->pf[i].revents & POLLOUT && flush_line(s, l) < 0)
      return GT_ESYS;
    if (s->pf[i].revents & POLLIN) {
      uint8_t buf[4096];
      ssize_t got = read(l->fd, buf, sizeof buf);
      if (got > 0) {
        deliver(dctx, i, buf, (size_t)got);
        chunks++;
        continue;
      }
      if (got < 0 && (errno == EAGAIN || errno == EINTR))
        continue;
    }
    if (s->pf[i].revents & (POLLHUP | POLLERR | POLLNVAL) && !(s->pf[i].revents & POLLIN)) {
      snprintf(s->err, sizeof s->err,
               "%s: the line hung up (for a pseudo-terminal: did `gridtrace array` stop?)",
               l->path);
      return GT_EFAIL;
    }
  }
  return chunks;
}

static const char *s_name(void *ctx, unsigned i) {
  serial_set *s = ctx;
  return i < s->n ? s->line[i].path : "?";
}

static const char *s_error(void *ctx) {
  return ((serial_set *)ctx)->err;
}

static void s_close(void *ctx) {
  serial_set *s = ctx;
  for (unsigned i = 0; i < s->n; i++) {
    if (s->line[i].fd >= 0) {
      /* let what is queued go out (the last ACK), but never hang on it */
      flush_line(s, &s->line[i]);
      close(s->line[i].fd);
    }
    free(s->line[i].out);
  }
  free(s->line);
  free(s->pf);
  free(s);
}

/* Why an open or tcgetattr failed, as a code: GT_EINVAL when the path
 * names no serial port (nothing there, a directory, a file or device that
 * is not a terminal, a device node with no device behind it), GT_ESYS when
 * a port is there but the system would not give it (no permission, busy,
 * out of descriptors, an I/O error). */
static int port_error_code(int e) {
  switch (e) {
  case ENOENT:
  case ENOTDIR:
  case EISDIR:
  case ENXIO:
  case ENODEV:
  case ENOTTY:
    return GT_EINVAL;
  default:
    return GT_ESYS;
  }
}

static int open_port(serial_line *l, speed_t speed, char *err, size_t errcap) {
  l->fd = open(l->path, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (l->fd < 0) {
    int e = errno;
    snprintf(err, errcap, "--port %s: cannot open: %s", l->path, strerror(e));
    return port_error_code(e);
  }
  struct termios t;
  if (tcgetattr(l->fd, &t) != 0) {
    int e = errno;
    snprintf(err, errcap, "--port %s: not a serial port or terminal: %s", l->path, strerror(e));
    return port_error_code(e);
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(tcflag_t)(CSTOPB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (cfsetispeed(&t, speed) != 0 || cfsetospeed(&t, speed) != 0 ||
      tcsetattr(l->fd, TCSANOW, &t) != 0) {
    snprintf(err, errcap, "--port %s: cannot set raw mode and speed: %s", l->path, strerror(errno));
    return GT_ESYS;
  }
  tcflush(l->fd, TCIOFLUSH); /* nothing stale from before we opened it */
  return GT_OK;
}

/* Copy entry i of the --port list (starting at p) into l->path, checking
 * it is neither empty, too long nor a repeat of an earlier entry; *next is
 * where entry i + 1 starts. */
static int port_entry(serial_set *s, unsigned i, const char *ports, const char *p,
                      const char **next, char *err, size_t errcap) {
  const char *end = strchr(p, ',');
  size_t len = end ? (size_t)(end - p) : strlen(p);
  if (len == 0 || len >= sizeof s->line[i].path) {
    snprintf(err, errcap, "--port: entry %u of '%s' is %s", i + 1, ports,
             len ? "too long" : "empty");
    return GT_EINVAL;
  }
  memcpy(s->line[i].path, p, len);
  for (unsigned k = 0; k < i; k++)
    if (!strcmp(s->line[k].path, s->line[i].path)) {
      snprintf(err, errcap, "--port %s is given twice (entries %u and %u)", s->line[i].path, k + 1,
               i + 1);
      return GT_EINVAL;
    }
  *next = end ? end + 1 : p + len;
  return GT_OK;
}

int gt_lines_open_serial(const char *ports, unsigned long baud, gt_line_ops **lines, char *err,
                         size_t errcap) {
  *lines = NULL;
  if (!gt_lines_baud_ok(baud)) {
    snprintf(err, errcap, "--baud %lu: not a rate a serial port can be set to", baud);
    return GT_EINVAL;
  }
  serial_set *s = calloc(1, sizeof *s);
  unsigned n = gt_lines_count(ports);
  if (s) {
    s->line = calloc(n, sizeof *s->line);
    s->pf = calloc(n, sizeof *s->pf);
  }
  if (!s || !s->line || !s->pf) {
    if (s) {
      free(s->line);
      free(s->pf);
    }
    free(s);
    snprintf(err, errcap, "--port %s: out of memory", ports);
    return GT_ENOMEM;
  }
  s->n = n;
  for (unsigned i = 0; i < n; i++)
    s->line[i].fd = -1;
  const char *p = ports;
  for (unsigned i = 0; i < n; i++) {
    int rc = port_entry(s, i, ports, p, &p, err, errcap);
    if (rc == GT_OK)
      rc = open_port(&s->line[i], baud_code(baud), err, errcap);
    if (rc != GT_OK) {
      s_close(s);
      return rc;
    }
  }
  s->ops.nlines = n;
  s->ops.write = s_write;
  s->ops.poll = s_poll;
  s->ops.name = s_name;
  s->ops.error = s_error;
  s->ops.close = s_close;
  s->ops.ctx = s;
  /* a few frame times at the line's speed (10 bits per byte), and never
   * below 50 ms: the node answers within its own timer's granularity */
  s->ops.rto_ms = (uint32_t)(50u + 3u * GT_HL_FRAME_MAX * 10u * 1000u / baud);
  *lines = &s->ops;
  return GT_OK;
}

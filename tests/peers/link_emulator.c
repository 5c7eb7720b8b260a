/* A network link with delay and loss, for kernels without tc's netem (CONFIG_NET_SCH_NETEM), from
 * netfilter's NFQUEUE and Debian's libnetfilter-queue: every packet that an iptables rule queues
 * (e.g. `iptables -A OUTPUT -o veth0 -j NFQUEUE --queue-num 0 --queue-bypass`) is dropped with
 * probability LOSS (Bernoulli, seeded) or let through DELAY milliseconds after it was queued.
 * The delay is the same for every packet, so packets leave in the order they came (as netem's
 * delay without jitter).
 *
 *   link_emulator [--queue N] [--delay-ms D] [--loss P] [--seed S]
 *
 * Runs until SIGINT or SIGTERM, then lets every held packet through and prints one line of counts
 * (queued, dropped, delayed, passed at once because the hold was full) on stderr. Prints "ready"
 * on stdout once bound to the queue. */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

#include <libnetfilter_queue/libnetfilter_queue.h>

#define HOLD_SLOTS 65536u

struct held {
  uint32_t id;
  int64_t due_ns;
};

static struct held hold[HOLD_SLOTS];
static unsigned head = 0, count = 0;
static int64_t delay_ns = 0;
static double loss = 0.0;
static uint64_t rng = 0x9E3779B97F4A7C15ull;
static unsigned long long n_queued = 0, n_dropped = 0, n_delayed = 0, n_overflow = 0;
static volatile sig_atomic_t stopping = 0;

static int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* SplitMix64, uniform in [0, 1). */
static double uniform(void) {
  uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static int on_packet(struct nfq_q_handle* qh, struct nfgenmsg* msg, struct nfq_data* nfa, void* data) {
  (void)msg;
  (void)data;
  const struct nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == NULL) return 0;
  const uint32_t id = ntohl(ph->packet_id);
  ++n_queued;
  if (loss > 0 && uniform() < loss) {
    ++n_dropped;
    return nfq_set_verdict(qh, id, NF_DROP, 0, NULL);
  }
  if (delay_ns <= 0) return nfq_set_verdict(qh, id, NF_ACCEPT, 0, NULL);
  if (count == HOLD_SLOTS) {
    ++n_overflow;
    return nfq_set_verdict(qh, id, NF_ACCEPT, 0, NULL);
  }
  hold[(head + count) % HOLD_SLOTS] = (struct held){id, now_ns() + delay_ns};
  ++count;
  ++n_delayed;
  return 0;
}

static void release(struct nfq_q_handle* qh, int all) {
  const int64_t now = now_ns();
  while (count > 0 && (all || hold[head].due_ns <= now)) {
    nfq_set_verdict(qh, hold[head].id, NF_ACCEPT, 0, NULL);
    head = (head + 1) % HOLD_SLOTS;
    --count;
  }
}

static void on_signal(int sig) {
  (void)sig;
  stopping = 1;
}

int main(int argc, char** argv) {
  unsigned queue = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (strcmp(argv[i], "--queue") == 0) {
      queue = (unsigned)strtoul(argv[i + 1], NULL, 10);
    } else if (strcmp(argv[i], "--delay-ms") == 0) {
      delay_ns = (int64_t)(strtod(argv[i + 1], NULL) * 1e6);
    } else if (strcmp(argv[i], "--loss") == 0) {
      loss = strtod(argv[i + 1], NULL);
    } else if (strcmp(argv[i], "--seed") == 0) {
      rng ^= strtoull(argv[i + 1], NULL, 10);
    } else {
      fprintf(stderr, "link_emulator: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (loss < 0 || loss > 1 || delay_ns < 0) {
    fprintf(stderr, "link_emulator: expected --loss in [0, 1] and --delay-ms >= 0\n");
    return 2;
  }
  struct nfq_handle* h = nfq_open();
  if (h == NULL) {
    fprintf(stderr, "link_emulator: nfq_open: %s\n", strerror(errno));
    return 1;
  }
  struct nfq_q_handle* qh = nfq_create_queue(h, (uint16_t)queue, on_packet, NULL);
  if (qh == NULL) {
    fprintf(stderr, "link_emulator: cannot bind queue %u: %s\n", queue, strerror(errno));
    nfq_close(h);
    return 1;
  }
  nfq_set_mode(qh, NFQNL_COPY_META, 0);  // the verdict needs only the packet's id
  nfq_set_queue_maxlen(qh, HOLD_SLOTS);
  const int fd = nfq_fd(h);
  int rcvbuf = 8 << 20;
  (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf);
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  printf("ready\n");
  fflush(stdout);

  char buf[4096] __attribute__((aligned));
  while (!stopping) {
    int64_t wait = 100000000;
    if (count > 0) {
      wait = hold[head].due_ns - now_ns();
      if (wait < 0) wait = 0;
    }
    const struct timespec timeout = {(time_t)(wait / 1000000000), (long)(wait % 1000000000)};
    struct pollfd p = {fd, POLLIN, 0};
    const int r = ppoll(&p, 1, &timeout, NULL);
    if (r > 0 && (p.revents & POLLIN)) {
      for (;;) {
        const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n <= 0) break;  // EAGAIN, or ENOBUFS (the kernel then let the packets pass: --queue-bypass)
        nfq_handle_packet(h, buf, (int)n);
      }
    }
    release(qh, 0);
  }
  release(qh, 1);
  fprintf(stderr, "link_emulator: queued %llu, dropped %llu, delayed %llu, passed at once %llu\n", n_queued, n_dropped,
          n_delayed, n_overflow);
  nfq_destroy_queue(qh);
  nfq_close(h);
  return 0;
}

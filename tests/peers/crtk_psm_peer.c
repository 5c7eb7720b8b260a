/* crtk_psm_peer: a simulated dVRK PSM's CRTK interface over ROS 2 topics, for RSOI's tests.
 *
 * A native Cyclone DDS program, compiled from the ROS 2 IDL that RSOI ships
 * (libraries/ros2/idl, rmw_cyclonedds' names) and linking nothing of RSOI, so that it checks
 * RSOI's ROS 2 endpoints from the outside. It behaves as the dVRK 2.x arm does over ROS 2
 * (interop.md §3):
 *   publishes  /<arm>/measured_cp       geometry_msgs/PoseStamped    RELIABLE, keep-last 100
 *              /<arm>/measured_cv       geometry_msgs/TwistStamped   RELIABLE, keep-last 100
 *              /<arm>/body/measured_cf  geometry_msgs/WrenchStamped  RELIABLE, keep-last 100
 *              /<arm>/operating_state   crtk_msgs/OperatingState     RELIABLE, TRANSIENT_LOCAL (latched)
 *   subscribes /<arm>/servo_cp          geometry_msgs/PoseStamped    RELIABLE, keep-last 1
 *              /<arm>/state_command     crtk_msgs/StringStamped      RELIABLE, keep-last 1
 * It starts DISABLED and homed; "enable" / "disable" / "pause" / "resume" / "home" / "unhome"
 * change its state as the dVRK's do; when ENABLED and homed it follows servo_cp with a
 * first-order lag. Every state command and state change is one line on stdout
 * ("state_command enable", "operating_state ENABLED"), flushed, for the tests to read.
 *
 * Usage: crtk_psm_peer [--arm PSM1] [--domain N] [--period-ms 10] [--lag-s 0.005]
 *                      [--initial X Y Z] [--duration S] [--echo | --echo-wait]
 * --echo: publish each servo_cp back on measured_cp at once (no lag, no period), polling without
 * pause but yielding the core between polls: the round-trip benchmark's mirror, as its own pong
 * spins; --echo-wait: the same, blocking on a waitset between samples. SIGINT / SIGTERM end it cleanly. */
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "crtk_msgs.h"
#include "geometry_msgs.h"

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int sig) {
  (void)sig;
  stop_requested = 1;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void stamp(std_msgs_msg_dds__Header_* h, const char* frame) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  h->stamp.sec = (int32_t)ts.tv_sec;
  h->stamp.nanosec = (uint32_t)ts.tv_nsec;
  h->frame_id = (char*)frame;
}

static dds_entity_t topic(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* arm, const char* name) {
  char full[256];
  snprintf(full, sizeof full, "rt/%s/%s", arm, name);
  dds_entity_t t = dds_create_topic(pp, desc, full, NULL, NULL);
  if (t < 0) {
    fprintf(stderr, "crtk_psm_peer: topic %s: %s\n", full, dds_strretcode(-t));
    exit(1);
  }
  return t;
}

static dds_qos_t* qos(int reliable_depth, int latched) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, reliable_depth);
  dds_qset_durability(q, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_writer_data_lifecycle(q, false);
  return q;
}

struct arm_state {
  const char* state; /* DISABLED, ENABLED, PAUSED, FAULT */
  bool homed;
  double x[3], v[3], target[3];
  bool has_target;
};

static void publish_state(dds_entity_t w, const struct arm_state* a, const char* frame) {
  crtk_msgs_msg_dds__OperatingState_ s;
  memset(&s, 0, sizeof s);
  stamp(&s.header, frame);
  s.state = (char*)a->state;
  s.is_homed = a->homed;
  s.is_busy = false;
  dds_write(w, &s);
  printf("operating_state %s%s\n", a->state, a->homed ? "" : " (not homed)");
  fflush(stdout);
}

static void apply_command(struct arm_state* a, const char* cmd) {
  printf("state_command %s\n", cmd);
  fflush(stdout);
  if (strcmp(cmd, "enable") == 0 || strcmp(cmd, "resume") == 0) {
    a->state = "ENABLED";
  } else if (strcmp(cmd, "disable") == 0) {
    a->state = "DISABLED";
    a->has_target = false;
  } else if (strcmp(cmd, "pause") == 0) {
    a->state = "PAUSED";
  } else if (strcmp(cmd, "home") == 0) {
    a->homed = true;
  } else if (strcmp(cmd, "unhome") == 0) {
    a->homed = false;
  } else {
    printf("unknown state_command %s ignored\n", cmd);
    fflush(stdout);
  }
}

int main(int argc, char** argv) {
  const char* arm = "PSM1";
  int domain = 0;
  double period_s = 0.010, lag_s = 0.005, duration_s = 0;
  bool echo = false, echo_wait = false;
  struct arm_state a = {"DISABLED", true, {0, 0, 0.02}, {0, 0, 0}, {0, 0, 0}, false};
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--arm") == 0 && i + 1 < argc) {
      arm = argv[++i];
    } else if (strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
      domain = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--period-ms") == 0 && i + 1 < argc) {
      period_s = atof(argv[++i]) * 1e-3;
    } else if (strcmp(argv[i], "--lag-s") == 0 && i + 1 < argc) {
      lag_s = atof(argv[++i]);
    } else if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
      duration_s = atof(argv[++i]);
    } else if (strcmp(argv[i], "--initial") == 0 && i + 3 < argc) {
      for (int k = 0; k < 3; ++k) a.x[k] = atof(argv[++i]);
    } else if (strcmp(argv[i], "--echo") == 0) {
      echo = true;
    } else if (strcmp(argv[i], "--echo-wait") == 0) {
      echo = echo_wait = true;
    } else {
      fprintf(stderr,
              "usage: crtk_psm_peer [--arm PSM1] [--domain N] [--period-ms 10] [--lag-s 0.005] "
              "[--initial X Y Z] [--duration S] [--echo | --echo-wait]\n");
      return 2;
    }
  }
  if (period_s <= 0 || lag_s < 0) {
    fprintf(stderr, "crtk_psm_peer: --period-ms must be > 0 and --lag-s >= 0\n");
    return 2;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "crtk_psm_peer: participant: %s\n", dds_strretcode(-pp));
    return 1;
  }
  dds_qos_t* state_q = qos(100, 0);
  dds_qos_t* latched_q = qos(100, 1);
  dds_qos_t* sub_q = qos(1, 0);
  dds_entity_t w_cp =
      dds_create_writer(pp, topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc, arm, "measured_cp"), state_q, NULL);
  dds_entity_t w_cv =
      dds_create_writer(pp, topic(pp, &geometry_msgs_msg_dds__TwistStamped__desc, arm, "measured_cv"), state_q, NULL);
  dds_entity_t w_cf = dds_create_writer(
      pp, topic(pp, &geometry_msgs_msg_dds__WrenchStamped__desc, arm, "body/measured_cf"), state_q, NULL);
  dds_entity_t w_os = dds_create_writer(pp, topic(pp, &crtk_msgs_msg_dds__OperatingState__desc, arm, "operating_state"),
                                        latched_q, NULL);
  dds_entity_t r_servo =
      dds_create_reader(pp, topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc, arm, "servo_cp"), sub_q, NULL);
  dds_entity_t r_cmd =
      dds_create_reader(pp, topic(pp, &crtk_msgs_msg_dds__StringStamped__desc, arm, "state_command"), sub_q, NULL);
  dds_delete_qos(state_q);
  dds_delete_qos(latched_q);
  dds_delete_qos(sub_q);
  if (w_cp < 0 || w_cv < 0 || w_cf < 0 || w_os < 0 || r_servo < 0 || r_cmd < 0) {
    fprintf(stderr, "crtk_psm_peer: cannot create the endpoints\n");
    return 1;
  }
  char frame[64];
  snprintf(frame, sizeof frame, "%s_base", arm);
  printf("crtk_psm_peer %s on domain %d: period %.1f ms, lag %.3f s%s\n", arm, domain, period_s * 1e3, lag_s,
         echo ? ", echo" : "");
  fflush(stdout);
  publish_state(w_os, &a, frame);

  /* --echo-wait blocks on the set-point's arrival (or a state command's). */
  const dds_entity_t waitset = dds_create_waitset(pp);
  dds_waitset_attach(waitset, dds_create_readcondition(r_servo, DDS_ANY_STATE), 0);
  dds_waitset_attach(waitset, dds_create_readcondition(r_cmd, DDS_ANY_STATE), 0);
  /* Loaned-sample buffers for take. */
  void* servo_buf[1] = {NULL};
  void* cmd_buf[1] = {NULL};
  dds_sample_info_t si;
  const double t_start = now_s();
  double next = t_start;
  uint64_t servo_received = 0, published = 0;
  while (!stop_requested && (duration_s <= 0 || now_s() - t_start < duration_s)) {
    while (dds_take(r_cmd, cmd_buf, &si, 1, 1) > 0) {
      if (si.valid_data) {
        const char* before = a.state;
        const bool homed = a.homed;
        apply_command(&a, ((crtk_msgs_msg_dds__StringStamped_*)cmd_buf[0])->string_);
        if (before != a.state || homed != a.homed) publish_state(w_os, &a, frame);
      }
      dds_return_loan(r_cmd, cmd_buf, 1);
    }
    while (dds_take(r_servo, servo_buf, &si, 1, 1) > 0) {
      if (si.valid_data) {
        const geometry_msgs_msg_dds__PoseStamped_* p = servo_buf[0];
        ++servo_received;
        if (echo) {
          geometry_msgs_msg_dds__PoseStamped_ out = *p;
          out.header.frame_id = frame;
          dds_write(w_cp, &out);
        } else if (strcmp(a.state, "ENABLED") == 0 && a.homed) {
          a.target[0] = p->pose.position.x;
          a.target[1] = p->pose.position.y;
          a.target[2] = p->pose.position.z;
          a.has_target = true;
        }
      }
      dds_return_loan(r_servo, servo_buf, 1);
    }
    if (echo) {
      if (echo_wait) {
        dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(100));
      } else {
        sched_yield(); /* spin, yielding the core between polls, as the benchmark's own pong does */
      }
      continue;
    }
    const double t = now_s();
    if (t < next) {
      dds_sleepfor(DDS_USECS(200));
      continue;
    }
    next += period_s;
    if (next < t) next = t + period_s; /* fell behind: no burst */
    /* First-order lag towards the last servo_cp (exact discretisation). */
    const double alpha = lag_s > 0 ? 1.0 - exp(-period_s / lag_s) : 1.0;
    for (int k = 0; k < 3; ++k) {
      const double before = a.x[k];
      if (a.has_target && strcmp(a.state, "ENABLED") == 0) a.x[k] += alpha * (a.target[k] - a.x[k]);
      a.v[k] = (a.x[k] - before) / period_s;
    }
    geometry_msgs_msg_dds__PoseStamped_ cp;
    memset(&cp, 0, sizeof cp);
    stamp(&cp.header, frame);
    cp.pose.position.x = a.x[0];
    cp.pose.position.y = a.x[1];
    cp.pose.position.z = a.x[2];
    cp.pose.orientation.w = 1.0;
    geometry_msgs_msg_dds__TwistStamped_ cv;
    memset(&cv, 0, sizeof cv);
    stamp(&cv.header, frame);
    cv.twist.linear.x = a.v[0];
    cv.twist.linear.y = a.v[1];
    cv.twist.linear.z = a.v[2];
    geometry_msgs_msg_dds__WrenchStamped_ cf;
    memset(&cf, 0, sizeof cf);
    stamp(&cf.header, frame);
    dds_write(w_cp, &cp);
    dds_write(w_cv, &cv);
    dds_write(w_cf, &cf);
    ++published;
  }
  printf("crtk_psm_peer %s: stopped; %llu servo_cp received, %llu measured_cp published, last state %s\n", arm,
         (unsigned long long)servo_received, (unsigned long long)published, a.state);
  fflush(stdout);
  dds_delete(pp);
  return 0;
}

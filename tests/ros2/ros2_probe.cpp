// ilmr-ros2-probe: a test helper on the ROS 2 bus (not installed).
//   topics SECONDS               every DDS publication and subscription seen
//                                (Cyclone's built-in discovery topics):
//                                `pub|sub TOPIC TYPE reliable|best_effort`
//   watch-cmd SECONDS [stamped]  each /cmd_vel sample as `T V W`, T when
//                                it was written (s since the epoch)
//   publish-cmd SECONDS V W      a second /cmd_vel publisher at 10 Hz
// Exit status 0, 2 on bad arguments or DDS errors.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <set>
#include <string>
#include <thread>

#include "ros2/convert.h"
#include "ros2/dds.h"

namespace {

using namespace ilmr::ros2;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void Topics(double seconds) {
  Entity p = MakeParticipant(0);
  std::set<std::string> seen;
  const auto start = Clock::now();
  const dds_entity_t pubs =
      Check(dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
            "reading DCPSPublication");
  const dds_entity_t subs =
      Check(dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
            "reading DCPSSubscription");
  while (Since(start) < seconds) {
    for (auto [reader, kind] : {std::pair{pubs, "pub"}, std::pair{subs, "sub"}}) {
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const int n = dds_read(reader, samples, infos, 16, 16);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        dds_reliability_kind_t rel = DDS_RELIABILITY_BEST_EFFORT;
        dds_duration_t block = 0;
        dds_qget_reliability(e->qos, &rel, &block);
        const std::string line =
            fmt::format("{} {} {} {}", kind, e->topic_name, e->type_name,
                        rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort");
        if (seen.insert(line).second) std::printf("%s\n", line.c_str());
      }
      if (n > 0) dds_return_loan(reader, samples, n);
    }
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void WatchCmd(double seconds, bool stamped) {
  Entity p = MakeParticipant(0);
  const dds_entity_t topic = MakeTopic(
      p.get(),
      stamped ? &geometry_msgs_msg_dds__TwistStamped__desc : &geometry_msgs_msg_dds__Twist__desc,
      "/cmd_vel");
  const dds_entity_t r = MakeReader(p.get(), topic, {true, false, 100});
  const auto start = Clock::now();
  while (Since(start) < seconds) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const int n = dds_take(r, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const TwistMsg& t = stamped ? static_cast<const TwistStampedMsg*>(samples[i])->twist
                                  : *static_cast<const TwistMsg*>(samples[i]);
      // When the publisher wrote it (its clock; the same host's here).
      std::printf("%.4f %.4f %.4f\n", infos[i].source_timestamp * 1e-9, t.linear.x, t.angular.z);
    }
    if (n > 0) {
      dds_return_loan(r, samples, n);
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void PublishCmd(double seconds, double v, double w) {
  Entity p = MakeParticipant(0);
  const dds_entity_t topic = MakeTopic(p.get(), &geometry_msgs_msg_dds__Twist__desc, "/cmd_vel");
  const dds_entity_t wr = MakeWriter(p.get(), topic, {true, false, 10});
  const auto start = Clock::now();
  while (Since(start) < seconds) {
    TwistMsg m{};
    m.linear.x = v;
    m.angular.z = w;
    dds_write(wr, &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    const double seconds = argc > 2 ? std::stod(argv[2]) : 0;
    if (cmd == "topics" && argc == 3) {
      Topics(seconds);
    } else if (cmd == "watch-cmd" && (argc == 3 || argc == 4)) {
      WatchCmd(seconds, argc == 4 && std::string(argv[3]) == "stamped");
    } else if (cmd == "publish-cmd" && argc == 5) {
      PublishCmd(seconds, std::stod(argv[3]), std::stod(argv[4]));
    } else {
      std::fprintf(stderr,
                   "usage: ilmr-ros2-probe topics S | watch-cmd S [stamped] | publish-cmd S V W\n");
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ilmr-ros2-probe: %s\n", e.what());
    return 2;
  }
  return 0;
}

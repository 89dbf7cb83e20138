// A thin RAII layer over Cyclone DDS's C API for the ROS 2 bus: a
// participant, and readers and writers of the idlc-generated ROS types with
// the QoS ROS 2 uses (ros2_options.h), XCDR1 encoding as rmw_cyclonedds
// writes it. Errors of the DDS calls throw DdsError with Cyclone's text.
#pragma once

#include <dds/dds.h>

#include <stdexcept>
#include <string>

#include "ros2/ros2_options.h"

namespace ilmr::ros2 {

struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks a DDS return code or entity; throws DdsError saying `what` failed.
dds_entity_t Check(dds_entity_t e, const char* what);

// An owned DDS entity (deleted with its children).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      Reset();
      e_ = o.e_;
      o.e_ = 0;
    }
    return *this;
  }
  ~Entity() { Reset(); }
  dds_entity_t get() const { return e_; }
  explicit operator bool() const { return e_ > 0; }
  void Reset() {
    if (e_ > 0) dds_delete(e_);
    e_ = 0;
  }

 private:
  dds_entity_t e_ = 0;
};

// The participant of one process on `domain`.
Entity MakeParticipant(uint32_t domain);
// The topic `ros_topic` (e.g. "/odom" → DDS "rt/odom") of a generated type.
dds_entity_t MakeTopic(dds_entity_t participant, const dds_topic_descriptor_t* type,
                       std::string_view ros_topic);
// A reader; `ignore_local`: samples written by this participant are not seen.
dds_entity_t MakeReader(dds_entity_t participant, dds_entity_t topic, const TopicQos& qos,
                        bool ignore_local = false);
dds_entity_t MakeWriter(dds_entity_t participant, dds_entity_t topic, const TopicQos& qos);

}  // namespace ilmr::ros2

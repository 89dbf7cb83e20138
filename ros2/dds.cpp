// The DDS helpers (see dds.h).
#include "ros2/dds.h"

#include <fmt/format.h>

namespace ilmr::ros2 {

dds_entity_t Check(dds_entity_t e, const char* what) {
  if (e < 0) throw DdsError(fmt::format("DDS: {} failed: {}", what, dds_strretcode(e)));
  return e;
}

Entity MakeParticipant(uint32_t domain) {
  return Entity(
      Check(dds_create_participant(domain, nullptr, nullptr), "creating the participant"));
}

dds_entity_t MakeTopic(dds_entity_t participant, const dds_topic_descriptor_t* type,
                       std::string_view ros_topic) {
  const std::string name = DdsTopicName(ros_topic);
  return Check(dds_create_topic(participant, type, name.c_str(), nullptr, nullptr),
               "creating a topic");
}

namespace {
dds_qos_t* QosOf(const TopicQos& q, bool reader) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(qos,
                      q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  // rmw_cyclonedds writes XCDR1 (plain CDR) for ROS types; readers also
  // accept XCDR2.
  const dds_data_representation_id_t reps[] = {DDS_DATA_REPRESENTATION_XCDR1,
                                               DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(qos, reader ? 2 : 1, reps);
  return qos;
}
}  // namespace

dds_entity_t MakeReader(dds_entity_t participant, dds_entity_t topic, const TopicQos& q,
                        bool ignore_local) {
  dds_qos_t* qos = QosOf(q, true);
  if (ignore_local) dds_qset_ignorelocal(qos, DDS_IGNORELOCAL_PARTICIPANT);
  const dds_entity_t r = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  return Check(r, "creating a reader");
}

dds_entity_t MakeWriter(dds_entity_t participant, dds_entity_t topic, const TopicQos& q) {
  dds_qos_t* qos = QosOf(q, false);
  const dds_entity_t w = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  return Check(w, "creating a writer");
}

}  // namespace ilmr::ros2

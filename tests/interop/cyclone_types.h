/* The Cyclone DDS client's view of the rdv types in one naming mode (docs/interop.md), so that
 * cyclone_client.c is one source for both:
 *  - native (default): idlc's C types of idl/rdv_msgs.idl (rdv::msg::UavState, keyed by
 *    team_id and the vehicle id), topics rdv/<name>;
 *  - RDV_ROS2_NAMING: idlc's C types of the DDS IDL rosidl makes of ros2/rdv_msgs/msg/<Msg>.msg
 *    (rdv_msgs::msg::dds_::UavState_, keyless, members and constants with a trailing
 *    underscore; written by ros2_dds_idl.py), topics rt/rdv/<name>.
 * RDV_T(Type): the C struct; RDV_DESC(Type): its topic descriptor; RDV_F(field): a member;
 * RDV_C(Type, NAME): an enumerator (native) or the message's constant (ROS 2). */
#ifndef RDV_CYCLONE_TYPES_H
#define RDV_CYCLONE_TYPES_H

#ifdef RDV_ROS2_NAMING
#include "MissionAnnouncement_.h"
#include "MissionEvent_.h"
#include "RendezvousPlan_.h"
#include "RendezvousRequest_.h"
#include "RendezvousStatus_.h"
#include "UavCommand_.h"
#include "UavState_.h"
#include "UgvState_.h"
#define RDV_T(Type) rdv_msgs_msg_dds__##Type##_
#define RDV_DESC(Type) rdv_msgs_msg_dds__##Type##__desc
#define RDV_F(field) field##_
#define RDV_C(Type, name) rdv_msgs_msg_dds__##Type##_Constants_##name##_
#define RDV_TOPIC_PREFIX "rt/"
#define RDV_NAMING "ros2"
#else
#include "rdv_msgs.h"
#define RDV_T(Type) rdv_msg_##Type
#define RDV_DESC(Type) rdv_msg_##Type##_desc
#define RDV_F(field) field
#define RDV_C(Type, name) rdv_msg_##name
#define RDV_TOPIC_PREFIX ""
#define RDV_NAMING "native"
#endif

#endif

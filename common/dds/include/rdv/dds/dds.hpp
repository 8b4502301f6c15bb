#pragma once

// Umbrella header of rdv_dds.

#include "rdv/dds/participant.hpp"
#include "rdv/dds/qos.hpp"
#include "rdv/dds/reader.hpp"
#include "rdv/dds/settings.hpp"
#include "rdv/dds/topics.hpp"
#include "rdv/dds/writer.hpp"

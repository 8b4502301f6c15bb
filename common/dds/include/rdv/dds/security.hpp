#pragma once

// DDS-Security credentials (docs/security.md): the files a participant needs from a folder made
// by launch_scripts/make_credentials.sh, and a check of them before Fast DDS sees them, so that
// a bad credential is reported in one line that names the file and the problem (Fast DDS itself
// only refuses to create the participant).

#include <string>

namespace rdv::dds {

/// The six files of one identity, as absolute paths.
struct SecurityFiles {
  std::string identity_ca;     ///< DIR/identity_ca.pem
  std::string certificate;     ///< DIR/<identity>.cert.pem
  std::string private_key;     ///< DIR/<identity>.key.pem
  std::string permissions_ca;  ///< DIR/permissions_ca.pem
  std::string governance;      ///< DIR/governance.p7s
  std::string permissions;     ///< DIR/<identity>.permissions.p7s
};

/// The files of `identity` (planner, uav, ugv, ...) in `dir`.
SecurityFiles security_files(const std::string& dir, const std::string& identity);

/// Throws DdsError (one line naming the file) unless: every file exists; the certificate chains
/// to the identity CA and is valid now; the key belongs to the certificate; the governance and
/// the permissions are S/MIME documents signed by the permissions CA; the permissions grant is
/// valid now.
void check_credentials(const SecurityFiles& files);

}  // namespace rdv::dds

#pragma once

// DDS-Security credentials (docs/security.md): the files a participant needs from a folder made
// by launch_scripts/make_credentials.sh, and a check of them before Fast DDS sees them, so that
// a bad credential is reported in one line that names the file and the problem (Fast DDS itself
// only refuses to create the participant).

#include <array>
#include <cstdint>
#include <map>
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

/// The first six bytes of the GUID prefix of every participant that authenticates with a
/// certificate: DDS-Security 1.1 (§9.3.3, PKI-DH) makes them from the SHA-256 of the
/// certificate's subject name (bit 0 set, then 47 bits of the hash), and the handshake refuses a
/// participant whose GUID does not come from its certificate. Two participants authenticated
/// with certificates of one subject share them.
using IdentityKey = std::array<std::uint8_t, 6>;
/// The key of the certificate in `cert_file`. Throws DdsError (naming the file) if unreadable.
IdentityKey identity_key(const std::string& cert_file);
/// The keys of the identities' certificates in `dir`: DIR/<role>.cert.pem for every role whose
/// file exists ("planner", "uav", "ugv", "view", and a fleet's vehicles, e.g. "uav2").
std::map<std::string, IdentityKey> role_identity_keys(const std::string& dir);

}  // namespace rdv::dds

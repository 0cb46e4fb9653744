// DDS Security for a stance participant (docs/security.md): the files of one
// identity in a folder made by deploy/stance-security init, checked before the
// participant is created, so that a missing, expired, unsigned or mismatched
// file is reported by name instead of as Fast DDS's "could not create the
// participant".
//
//   DIR/ca/identity_ca.pem       signs the identity certificates
//   DIR/ca/permissions_ca.pem    signs the governance and the permissions
//   DIR/governance.p7s           the domain's rules (S/MIME, signed)
//   DIR/<identity>/cert.pem      the participant's certificate
//   DIR/<identity>/key.pem       its private key
//   DIR/<identity>/permissions.p7s  what it may publish and subscribe to (signed)
#pragma once

#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "stance/bus/bus.hpp"

namespace stance::bus {

/// One identity's security files, checked (LoadSecurityFiles).
struct SecurityFiles {
  std::string dir;       ///< absolute
  std::string identity;  ///< the folder's name: sim, phase1, observer, ...
  std::string identity_ca, certificate, private_key;  ///< absolute paths
  std::string permissions_ca, governance, permissions;
  std::string subject;   ///< the certificate's subject, RFC 2253 ("CN=phase1,O=stance,C=US")
  std::time_t not_after = 0;  ///< the earlier of the certificate's and the permissions' end
  /// Topic names or patterns (fnmatch) the permissions allow.
  std::vector<std::string> publish, subscribe;
};

/// Finds and checks DIR/<identity>'s files: each present and readable; the
/// certificate valid now and issued by the identity CA, the key its own; the
/// governance and the permissions signed by the permissions CA; the
/// permissions valid now and granted to the certificate's subject. Throws
/// BusError naming the file and what is wrong with it.
SecurityFiles LoadSecurityFiles(const std::string& dir, const std::string& identity);

/// The Fast DDS participant properties (dds.sec.*) that turn the builtin
/// PKI-DH authentication, Access-Permissions access control and AES-GCM-GMAC
/// crypto plugins on with these files (paths as file:// URIs).
std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& files);

/// Whether a granted topic list (names or fnmatch patterns) allows `topic`.
bool Grants(const std::vector<std::string>& granted, const std::string& topic);

}  // namespace stance::bus

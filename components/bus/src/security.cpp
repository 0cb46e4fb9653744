// DDS Security files: found, checked with OpenSSL (as Fast DDS's builtin
// plugins will read them), turned into participant properties.
#include "stance/bus/security.hpp"

#include <fnmatch.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <dirent.h>
#include <memory>
#include <set>

namespace stance::bus {

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
struct BioFree {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;

/// OpenSSL's last error, as text (and the queue emptied).
std::string OpensslError() {
  std::string text;
  unsigned long e;
  while ((e = ERR_get_error()) != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!text.empty()) text += "; ";
    text += buf;
  }
  return text.empty() ? "no detail from OpenSSL" : text;
}

std::string Absolute(const std::string& path) {
  char resolved[PATH_MAX];
  if (::realpath(path.c_str(), resolved) == nullptr) return path;
  return resolved;
}

bool IsDir(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

void RequireReadable(const std::string& path, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw BusError(path + ": missing (" + what + ")");
  }
  if (::access(path.c_str(), R_OK) != 0) throw BusError(path + ": not readable (" + what + ")");
}

/// The identities in DIR: its sub-folders that hold a certificate.
std::string IdentitiesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name == "." || name == ".." || name == "ca") continue;
      struct stat st;
      if (::stat((dir + "/" + name + "/cert.pem").c_str(), &st) == 0) names.push_back(name);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list.empty() ? "none" : list;
}

X509Ptr ReadCertificate(const std::string& path, const std::string& what) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  if (!in) throw BusError(path + ": cannot open (" + what + ")");
  X509Ptr cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!cert) throw BusError(path + ": not a PEM certificate (" + what + "): " + OpensslError());
  return cert;
}

std::string TimeText(const ASN1_TIME* t) {
  BioPtr out(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(out.get(), t);
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : "?";
}

std::time_t ToTime(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return 0;
  return ::timegm(&tm);
}

/// Valid now: not before its start, not after its end.
void CheckDates(X509* cert, const std::string& path, const std::string& what) {
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) {
    throw BusError(path + ": not valid yet (" + what + " valid from " +
                   TimeText(X509_get0_notBefore(cert)) + ")");
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) {
    throw BusError(path + ": expired on " + TimeText(X509_get0_notAfter(cert)) + " (" + what +
                   "; make new files with deploy/stance-security init)");
  }
}

std::string Rfc2253(X509_NAME* name) {
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), name, 0, XN_FLAG_RFC2253);
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : "";
}

/// A distinguished name as its set of "type=value" attributes (blanks
/// around each trimmed): the comparison Fast DDS makes of a grant's
/// subject_name with the certificate's subject, whatever the order.
std::multiset<std::string> Attributes(const std::string& dn) {
  std::multiset<std::string> out;
  std::string cur;
  const auto flush = [&] {
    const auto b = cur.find_first_not_of(' ');
    const auto e = cur.find_last_not_of(' ');
    std::string a = b == std::string::npos ? "" : cur.substr(b, e - b + 1);
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      std::string type = a.substr(0, eq), value = a.substr(eq + 1);
      while (!type.empty() && type.back() == ' ') type.pop_back();
      while (!value.empty() && value.front() == ' ') value.erase(value.begin());
      a = type + "=" + value;
    }
    out.insert(a);
    cur.clear();
  };
  for (std::size_t i = 0; i < dn.size(); ++i) {
    if (dn[i] == '\\' && i + 1 < dn.size()) {
      cur += dn[++i];
    } else if (dn[i] == ',') {
      flush();
    } else {
      cur += dn[i];
    }
  }
  flush();
  return out;
}

/// The signed content of an S/MIME document, verified against `store` as
/// Fast DDS's Access-Permissions plugin does (PKCS7_verify, PKCS7_TEXT).
std::string VerifySigned(const std::string& path, X509_STORE* store, const std::string& ca_path,
                         const std::string& what) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  if (!in) throw BusError(path + ": cannot open (" + what + ")");
  BIO* indata_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &indata_raw));
  BioPtr indata(indata_raw);
  if (!p7) {
    ERR_clear_error();
    throw BusError(path + ": not signed (" + what +
                   " must be an S/MIME document signed by the permissions CA: openssl smime -sign "
                   "-text, as deploy/stance-security init does)");
  }
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, indata.get(), out.get(), PKCS7_TEXT) != 1) {
    throw BusError(path + ": its signature does not verify against the permissions CA " + ca_path +
                   " (" + what + "; signed by another CA, or changed since): " + OpensslError());
  }
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : "";
}

std::string StripComments(std::string xml) {
  for (std::size_t b; (b = xml.find("<!--")) != std::string::npos;) {
    const std::size_t e = xml.find("-->", b);
    xml.erase(b, e == std::string::npos ? std::string::npos : e + 3 - b);
  }
  return xml;
}

/// The text of every <tag>...</tag> in `xml` (no nesting of the same tag).
std::vector<std::string> Elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  for (std::size_t pos = 0;;) {
    const std::size_t b = xml.find(open, pos);
    if (b == std::string::npos) break;
    const std::size_t e = xml.find(close, b + open.size());
    if (e == std::string::npos) break;
    out.push_back(xml.substr(b + open.size(), e - b - open.size()));
    pos = e + close.size();
  }
  return out;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

/// "YYYY-mm-ddTHH:MM:SS" (the permissions' dateTime) as UTC; -1 when not that.
std::time_t ParseDateTime(const std::string& text) {
  std::tm tm{};
  const char* end = ::strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr) return -1;
  return ::timegm(&tm);
}

std::string UtcText(std::time_t t) {
  char buf[32];
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S UTC", &tm);
  return buf;
}

}  // namespace

SecurityFiles LoadSecurityFiles(const std::string& dir_in, const std::string& identity) {
  if (dir_in.empty()) throw BusError("--security: no folder given");
  if (!IsDir(dir_in)) {
    throw BusError("--security " + dir_in +
                   ": no such folder (make one with: deploy/stance-security init " + dir_in + ")");
  }
  if (identity.empty() || identity.find('/') != std::string::npos || identity == "ca" ||
      identity == "." || identity == "..") {
    throw BusError("--identity '" + identity + "': not an identity of " + dir_in + " (it has: " +
                   IdentitiesIn(dir_in) + ")");
  }
  SecurityFiles f;
  f.dir = Absolute(dir_in);
  f.identity = identity;
  const std::string id_dir = f.dir + "/" + identity;
  if (!IsDir(id_dir)) {
    throw BusError(id_dir + ": no such identity (--identity " + identity + "; " + f.dir +
                   " has: " + IdentitiesIn(f.dir) + ")");
  }
  f.identity_ca = f.dir + "/ca/identity_ca.pem";
  f.permissions_ca = f.dir + "/ca/permissions_ca.pem";
  f.governance = f.dir + "/governance.p7s";
  f.certificate = id_dir + "/cert.pem";
  f.private_key = id_dir + "/key.pem";
  f.permissions = id_dir + "/permissions.p7s";
  RequireReadable(f.identity_ca, "the identity CA");
  RequireReadable(f.permissions_ca, "the permissions CA");
  RequireReadable(f.governance, "the signed governance document");
  RequireReadable(f.certificate, "identity " + identity + "'s certificate");
  RequireReadable(f.private_key, "identity " + identity + "'s private key");
  RequireReadable(f.permissions, "identity " + identity + "'s signed permissions");

  // Identity: the certificate, issued by the identity CA, valid now; the key its own.
  X509Ptr identity_ca = ReadCertificate(f.identity_ca, "the identity CA");
  CheckDates(identity_ca.get(), f.identity_ca, "the identity CA");
  X509Ptr cert = ReadCertificate(f.certificate, "identity " + identity + "'s certificate");
  CheckDates(cert.get(), f.certificate, "identity " + identity + "'s certificate");
  {
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), identity_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      const int err = X509_STORE_CTX_get_error(ctx.get());
      ERR_clear_error();
      throw BusError(f.certificate + ": not valid against the identity CA " + f.identity_ca + " (" +
                     X509_verify_cert_error_string(err) + ")");
    }
  }
  {
    BioPtr in(BIO_new_file(f.private_key.c_str(), "r"));
    KeyPtr key(in ? PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!key) {
      throw BusError(f.private_key + ": not a PEM private key without a pass phrase: " +
                     OpensslError());
    }
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      throw BusError(f.private_key + ": not the private key of " + f.certificate);
    }
  }
  f.subject = Rfc2253(X509_get_subject_name(cert.get()));
  f.not_after = ToTime(X509_get0_notAfter(cert.get()));

  // Access: governance and permissions signed by the permissions CA, the
  // permissions granted to this certificate's subject and valid now.
  X509Ptr permissions_ca = ReadCertificate(f.permissions_ca, "the permissions CA");
  CheckDates(permissions_ca.get(), f.permissions_ca, "the permissions CA");
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), permissions_ca.get());
  const std::string governance =
      VerifySigned(f.governance, store.get(), f.permissions_ca, "the governance document");
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    throw BusError(f.governance + ": signed, but not a governance document (no <domain_access_rules>)");
  }
  const std::string permissions = StripComments(VerifySigned(
      f.permissions, store.get(), f.permissions_ca, "identity " + identity + "'s permissions"));
  const std::vector<std::string> subjects = Elements(permissions, "subject_name");
  if (subjects.empty()) {
    throw BusError(f.permissions + ": signed, but not a permissions document (no <subject_name>)");
  }
  bool granted = false;
  for (const auto& s : subjects) granted = granted || Attributes(Trim(s)) == Attributes(f.subject);
  if (!granted) {
    throw BusError(f.permissions + ": grants '" + Trim(subjects.front()) + "', but " +
                   f.certificate + " is '" + f.subject +
                   "' (the certificate and the permissions of different identities)");
  }
  const std::vector<std::string> from = Elements(permissions, "not_before");
  const std::vector<std::string> until = Elements(permissions, "not_after");
  if (from.empty() || until.empty()) {
    throw BusError(f.permissions + ": no <validity> with <not_before> and <not_after>");
  }
  const std::time_t nb = ParseDateTime(Trim(from.front())), na = ParseDateTime(Trim(until.front()));
  if (nb < 0 || na < 0) {
    throw BusError(f.permissions + ": <validity> times are not YYYY-mm-ddTHH:MM:SS");
  }
  const std::time_t now = std::time(nullptr);
  if (now < nb) throw BusError(f.permissions + ": not valid before " + UtcText(nb));
  if (now > na) {
    throw BusError(f.permissions + ": expired on " + UtcText(na) +
                   " (make new files with deploy/stance-security init)");
  }
  f.not_after = std::min(f.not_after, na);
  for (const auto& section : Elements(permissions, "publish")) {
    for (const auto& t : Elements(section, "topic")) f.publish.push_back(Trim(t));
  }
  for (const auto& section : Elements(permissions, "subscribe")) {
    for (const auto& t : Elements(section, "topic")) f.subscribe.push_back(Trim(t));
  }
  return f;
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& f) {
  const auto uri = [](const std::string& path) { return "file://" + path; };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

bool Grants(const std::vector<std::string>& granted, const std::string& topic) {
  for (const auto& pattern : granted) {
    if (::fnmatch(pattern.c_str(), topic.c_str(), 0) == 0) return true;
  }
  return false;
}

}  // namespace stance::bus

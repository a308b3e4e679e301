#include "tests/testing/tls_certificates.h"

#include <fstream>
#include <stdexcept>

#include "tests/testing/command_runner.h"

namespace textile::testing {
namespace {

namespace fs = std::filesystem;

void Openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  const CommandResult r = RunCommand(argv, {.merge_stderr = true, .timeout_s = 60});
  if (r.exit_code != 0) throw std::runtime_error("openssl " + args.front() + ": " + r.Describe() + "\n" + r.out);
}

// A self-signed CA certificate and its key: DIR/NAME.pem, DIR/NAME.key.
void MakeCa(const fs::path& dir, const std::string& name) {
  Openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-days", "2",
           "-subj", "/CN=textile test " + name, "-keyout", (dir / (name + ".key")).string(), "-out",
           (dir / (name + ".pem")).string()});
}

// A certificate the CA `ca` issues with the extensions `extensions` (an openssl extfile line).
void Issue(const fs::path& dir, const std::string& ca, const std::string& name, const std::string& extensions) {
  const fs::path key = dir / (name + ".key"), csr = dir / (name + ".csr"), ext = dir / (name + ".ext");
  Openssl({"req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-subj",
           "/CN=" + name, "-keyout", key.string(), "-out", csr.string()});
  std::ofstream(ext) << extensions << "\n";
  Openssl({"x509", "-req", "-in", csr.string(), "-CA", (dir / (ca + ".pem")).string(), "-CAkey",
           (dir / (ca + ".key")).string(), "-CAcreateserial", "-days", "2", "-extfile", ext.string(), "-out",
           (dir / (name + ".pem")).string()});
}

}  // namespace

TlsCertificates MakeTlsCertificates(const fs::path& dir) {
  fs::create_directories(dir);
  MakeCa(dir, "ca");
  MakeCa(dir, "other_ca");
  Issue(dir, "ca", "server",
        "subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth");
  Issue(dir, "ca", "client", "extendedKeyUsage=clientAuth");
  Issue(dir, "other_ca", "other_client", "extendedKeyUsage=clientAuth");
  TlsCertificates c;
  c.ca = dir / "ca.pem";
  c.server_cert = dir / "server.pem";
  c.server_key = dir / "server.key";
  c.client_cert = dir / "client.pem";
  c.client_key = dir / "client.key";
  c.other_ca = dir / "other_ca.pem";
  c.other_client_cert = dir / "other_client.pem";
  c.other_client_key = dir / "other_client.key";
  return c;
}

}  // namespace textile::testing

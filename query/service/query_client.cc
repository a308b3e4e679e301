#include "query/service/query_client.h"

#include <fstream>
#include <netdb.h>
#include <sstream>
#include <stdexcept>
#include <sys/socket.h>

#include "indexer/core/sample_error.h"
#include "indexer/io/diligent_format.h"
#include "indexer/serving/host_port.h"

namespace textile::query {
namespace fs = std::filesystem;
namespace {

std::string ReadBytes(const fs::path& path, const std::string& id) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SampleError(id, "cannot read " + path.string());
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// "ipv4:1.2.3.4:5" or "ipv6:[::1]:5": the first address HOST resolves to.
std::string Resolve(const std::string& server) {
  const auto [host, port] = serving::SplitHostPort(server);
  std::string name = host;
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') name = name.substr(1, name.size() - 2);
  addrinfo hints{}, *result = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (getaddrinfo(name.c_str(), std::to_string(port).c_str(), &hints, &result) != 0 || !result)
    throw std::invalid_argument("cannot resolve '" + host + "'");
  char text[NI_MAXHOST];
  const bool ok = getnameinfo(result->ai_addr, result->ai_addrlen, text, sizeof(text), nullptr, 0,
                              NI_NUMERICHOST) == 0;
  const bool v6 = result->ai_family == AF_INET6;
  freeaddrinfo(result);
  if (!ok) throw std::invalid_argument("cannot resolve '" + host + "'");
  return v6 ? "ipv6:[" + std::string(text) + "]:" + std::to_string(port)
            : "ipv4:" + std::string(text) + ":" + std::to_string(port);
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& servers,
                                           const serving::ClientSecurityOptions& security,
                                           int max_message_bytes) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(max_message_bytes);
  args.SetMaxSendMessageSize(max_message_bytes);
  if (servers.find(',') == std::string::npos)
    return serving::CreateChannel(servers, security, args);
  // One target naming every address: ipv4:a:1,b:2 (a scheme applies to the whole list).
  std::stringstream in(servers);
  std::string scheme, list;
  for (std::string server; std::getline(in, server, ',');) {
    if (server.empty()) continue;
    const std::string address = Resolve(server);
    const auto colon = address.find(':');
    const std::string s = address.substr(0, colon);
    if (!scheme.empty() && s != scheme)
      throw std::invalid_argument("--server mixes IPv4 and IPv6 addresses");
    scheme = s;
    list += (list.empty() ? "" : ",") + address.substr(colon + 1);
  }
  args.SetLoadBalancingPolicyName("round_robin");
  return serving::CreateChannel(scheme + ":" + list, security, args);
}

void SetQueryFromPath(const fs::path& path, const std::string& id, v1::SearchRequest* request) {
  request->set_query_id(id);
  if (!fs::is_directory(path)) {
    if (!fs::exists(path)) throw SampleError(id, "no such file: " + path.string());
    request->set_image(ReadBytes(path, id));
    return;
  }
  // The reader validates the directory and gives the lights; the images go as their bytes.
  const PhotometricSample sample = io::ReadPhotometricSample(path, id);
  if (sample.albedo_only) {
    request->set_image(ReadBytes(path / sample.filenames.at(0), id));
    return;
  }
  v1::PhotometricCapture* capture = request->mutable_capture();
  for (size_t i = 0; i < sample.filenames.size(); ++i) {
    capture->add_images(ReadBytes(path / sample.filenames[i], id));
    v1::CaptureLight* light = capture->add_lights();
    light->set_x(sample.light_directions[i][0]);
    light->set_y(sample.light_directions[i][1]);
    light->set_z(sample.light_directions[i][2]);
    if (i < sample.light_intensities.size()) {
      light->set_r(sample.light_intensities[i][0]);
      light->set_g(sample.light_intensities[i][1]);
      light->set_b(sample.light_intensities[i][2]);
    }
  }
  if (fs::exists(path / "mask.png")) capture->set_mask(ReadBytes(path / "mask.png", id));
}

nlohmann::json ResponseToJson(const std::string& query_id, const v1::SearchResponse& response) {
  nlohmann::json matches = nlohmann::json::array();
  for (const v1::Match& m : response.matches())
    matches.push_back({{"id", m.id()},
                       {"class", m.class_name()},
                       {"distance", m.distance()},
                       {"rotation_deg", m.rotation_deg()},
                       {"scale", m.scale()}});
  return {{"query", query_id}, {"matches", matches}};
}

}  // namespace textile::query

// rfgraspctl: the operator's command line for rfgraspd.
//   rfgraspctl retrieve --epc 3034257BF7194E4000000001 [--bin bin-0] [--wait]
//   rfgraspctl sort --class soap [--bin bin-0] | inventory | list | show t-3 | cancel t-3
//   rfgraspctl requeue t-3 | cell | estop [--reason ...] | reset | plugins
//   rfgraspctl reload planner [--path lib.so] | events [--last-event-id N]
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "clients/http_client.hpp"

namespace {

using nlohmann::json;
using rfgrasp::client::Endpoint;

int show(const rfgrasp::Expected<rfgrasp::client::Response>& r) {
  if (!r) {
    std::cerr << "rfgraspctl: " << r.error().message << "\n";
    return 3;
  }
  json j = json::parse(r->body, nullptr, false);
  if (r->status >= 400) {
    std::cerr << "rfgraspctl: " << r->status << " "
              << (j.is_object() ? j.value("detail", r->body) : r->body) << "\n";
    return 1;
  }
  std::cout << (j.is_discarded() ? r->body : j.dump(2)) << "\n";
  return 0;
}

int submit(const Endpoint& ep, const json& body, const std::string& key, bool wait) {
  std::map<std::string, std::string> headers;
  if (!key.empty()) headers["Idempotency-Key"] = key;
  auto r = rfgrasp::client::request(ep, "POST", "/v1/tasks", body.dump(), headers);
  if (!wait || !r || r->status >= 400) return show(r);
  const std::string id = json::parse(r->body)["id"];
  std::cerr << "queued " << id << "; waiting\n";
  std::string last_phase;
  while (true) {
    auto t = rfgrasp::client::request(ep, "GET", "/v1/tasks/" + id);
    if (!t || t->status != 200) return show(t);
    const json j = json::parse(t->body);
    const std::string state = j["state"];
    if (j["phase"] != last_phase) {
      last_phase = j["phase"];
      std::cerr << "  " << state << " / " << last_phase << "\n";
    }
    if (state != "queued" && state != "running") {
      std::cout << j.dump(2) << "\n";
      return state == "succeeded" ? 0 : 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rfgraspctl: talk to rfgraspd"};
  std::string url = "http://127.0.0.1:8080", token;
  app.add_option("--url", url, "daemon address")->capture_default_str()->envname("RFGRASP_URL");
  app.add_option("--token", token, "bearer token")->envname("RFGRASP_TOKEN");
  app.require_subcommand(1);

  std::string epc, bin, cls, key, id, reason, path, slot;
  bool wait = false;
  int priority = 0;
  long long last_event_id = 0;
  auto* retrieve = app.add_subcommand("retrieve", "retrieve one tagged item into a bin");
  retrieve->add_option("--epc", epc, "the tag's EPC (24 hex digits)")->required();
  auto* sort = app.add_subcommand("sort", "sort every item of a class into a bin");
  sort->add_option("--class", cls, "item class")->required();
  auto* inventory = app.add_subcommand("inventory", "read and locate every tag");
  for (auto* s : {retrieve, sort, inventory}) {
    s->add_option("--priority", priority, "higher runs first");
    s->add_option("--idempotency-key", key, "retry-safe key");
    s->add_flag("--wait", wait, "follow the task until it ends");
  }
  for (auto* s : {retrieve, sort}) s->add_option("--bin", bin, "place bin");
  app.add_subcommand("list", "list tasks");
  auto* showc = app.add_subcommand("show", "show a task");
  auto* cancel = app.add_subcommand("cancel", "cancel a task");
  auto* requeue = app.add_subcommand("requeue", "queue an interrupted or failed task again");
  for (auto* s : {showc, cancel, requeue}) s->add_option("id", id, "task id")->required();
  app.add_subcommand("cell", "cell state");
  app.add_subcommand("tags", "tags of the latest inventory");
  auto* estop = app.add_subcommand("estop", "emergency stop");
  estop->add_option("--reason", reason, "why");
  app.add_subcommand("reset", "clear a fault or e-stop");
  app.add_subcommand("plugins", "plugins and swap history");
  auto* reload = app.add_subcommand("reload", "hot-reload a plugin slot");
  reload->add_option("slot", slot, "planner | grasp_policy")->required();
  reload->add_option("--path", path, "plugin file (default: the configured one)");
  auto* events = app.add_subcommand("events", "follow the event stream");
  events->add_option("--last-event-id", last_event_id, "resume after this event id");
  CLI11_PARSE(app, argc, argv);

  auto ep = rfgrasp::client::parseUrl(url);
  if (!ep) {
    std::cerr << "rfgraspctl: " << ep.error().message << "\n";
    return 2;
  }
  ep->token = token;
  using rfgrasp::client::request;
  const std::string cmd = app.get_subcommands().front()->get_name();
  auto withCommon = [&](json j) {
    if (!bin.empty()) j["bin"] = bin;
    if (priority != 0) j["priority"] = priority;
    return j;
  };
  if (cmd == "retrieve")
    return submit(*ep, withCommon({{"kind", "retrieve"}, {"epc", epc}}), key, wait);
  if (cmd == "sort") return submit(*ep, withCommon({{"kind", "sort"}, {"class", cls}}), key, wait);
  if (cmd == "inventory") return submit(*ep, withCommon({{"kind", "inventory"}}), key, wait);
  if (cmd == "list") return show(request(*ep, "GET", "/v1/tasks"));
  if (cmd == "show") return show(request(*ep, "GET", "/v1/tasks/" + id));
  if (cmd == "cancel") return show(request(*ep, "POST", "/v1/tasks/" + id + "/cancel"));
  if (cmd == "requeue") return show(request(*ep, "POST", "/v1/tasks/" + id + "/requeue"));
  if (cmd == "cell") return show(request(*ep, "GET", "/v1/cell"));
  if (cmd == "tags") return show(request(*ep, "GET", "/v1/tags"));
  if (cmd == "estop") {
    return show(request(*ep, "POST", "/v1/cell/estop",
                        reason.empty() ? "" : json{{"reason", reason}}.dump()));
  }
  if (cmd == "reset") return show(request(*ep, "POST", "/v1/cell/reset"));
  if (cmd == "plugins") return show(request(*ep, "GET", "/v1/plugins"));
  if (cmd == "reload") {
    return show(request(*ep, "POST", "/v1/plugins/" + slot + "/reload",
                        path.empty() ? "" : json{{"path", path}}.dump()));
  }
  if (cmd == "events") {
    ep->timeout_s = 24 * 3600.0;
    auto r = rfgrasp::client::readEvents(*ep, last_event_id, [](const rfgrasp::client::Event& e) {
      std::cout << (e.id.empty() ? "-" : e.id) << " " << e.type << " " << e.data << std::endl;
      return true;
    });
    if (!r) {
      std::cerr << "rfgraspctl: " << r.error().message << "\n";
      return 3;
    }
    return 0;
  }
  return 2;
}

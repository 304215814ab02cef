#include "api/static_assets.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "api/router.hpp"
#include "api/test/memory_service.hpp"

namespace rfgrasp::api {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

HttpRequest get(const std::string& target, const std::string& method = "GET") {
  return HttpRequest{method, target, {{"host", "127.0.0.1:8080"}}, ""};
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A folder of assets beside a secret it must never serve, and a router over it.
class StaticAssetsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("rfgrasp-assets-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "dashboard" / "test");
    write(root_ / "secret.txt", "the operator's token");
    write(root_ / "dashboard" / "index.html", "<!doctype html><title>rfgrasp</title>");
    write(root_ / "dashboard" / "app.js", "export const x = 1;\n");
    write(root_ / "dashboard" / "style.css", "body { margin: 0 }\n");
    write(root_ / "dashboard" / "icon.svg", "<svg xmlns='http://www.w3.org/2000/svg'/>");
    write(root_ / "dashboard" / "notes.md", "# not an asset type\n");
    write(root_ / "dashboard" / ".hidden.js", "hidden\n");
    write(root_ / "dashboard" / "test" / "page_test.py", "print('test')\n");
    fs::create_symlink(root_ / "secret.txt", root_ / "dashboard" / "linked.svg");
    assets_.emplace(root_ / "dashboard");
    router_.setDashboard(&*assets_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  std::optional<StaticAssets> assets_;
  testing::MemoryService svc_;
  Router router_{svc_, Authorizer::open(), ""};
};

TEST_F(StaticAssetsTest, ServesEachFileWithItsType) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"/", "text/html; charset=utf-8"},
      {"/dashboard/index.html", "text/html; charset=utf-8"},
      {"/dashboard/app.js", "text/javascript; charset=utf-8"},
      {"/dashboard/style.css", "text/css; charset=utf-8"},
      {"/dashboard/icon.svg", "image/svg+xml"},
  };
  for (const auto& [target, type] : cases) {
    auto r = router_.handle(get(target));
    EXPECT_EQ(r.status, 200) << target << ": " << r.body;
    EXPECT_EQ(r.content_type, type) << target;
    EXPECT_EQ(r.headers["Cache-Control"], "no-cache") << target;
    EXPECT_EQ(r.headers["X-Content-Type-Options"], "nosniff") << target;
    EXPECT_FALSE(r.headers["ETag"].empty()) << target;
  }
  EXPECT_EQ(router_.handle(get("/")).body, "<!doctype html><title>rfgrasp</title>");
  EXPECT_EQ(router_.handle(get("/dashboard/app.js")).body, "export const x = 1;\n");
  // The page may load only its own files.
  auto page = router_.handle(get("/"));
  EXPECT_NE(page.headers["Content-Security-Policy"].find("default-src 'self'"), std::string::npos);
  EXPECT_EQ(router_.handle(get("/dashboard/app.js")).headers.count("Content-Security-Policy"), 0u);
}

TEST_F(StaticAssetsTest, IfNoneMatchAnswers304UntilTheFileChanges) {
  auto first = router_.handle(get("/dashboard/app.js"));
  const std::string etag = first.headers["ETag"];
  ASSERT_EQ(etag.front(), '"');
  auto again = get("/dashboard/app.js");
  again.headers["if-none-match"] = etag;
  auto not_modified = router_.handle(again);
  EXPECT_EQ(not_modified.status, 304);
  EXPECT_TRUE(not_modified.body.empty());
  EXPECT_TRUE(not_modified.content_type.empty());
  EXPECT_EQ(not_modified.headers["ETag"], etag);
  // A list, a weak form of the same tag, and * match; another tag does not.
  for (const std::string& header : {"\"other\", " + etag, "W/" + etag, std::string("*")}) {
    again.headers["if-none-match"] = header;
    EXPECT_EQ(router_.handle(again).status, 304) << header;
  }
  again.headers["if-none-match"] = "\"0000000000000000\"";
  EXPECT_EQ(router_.handle(again).status, 200);
  // The file is read when asked for: an edit is served at once, under a new tag.
  write(root_ / "dashboard" / "app.js", "export const x = 2;\n");
  again.headers["if-none-match"] = etag;
  auto edited = router_.handle(again);
  EXPECT_EQ(edited.status, 200);
  EXPECT_EQ(edited.body, "export const x = 2;\n");
  EXPECT_NE(edited.headers["ETag"], etag);
}

TEST_F(StaticAssetsTest, NothingOutsideTheFolderNorOtherThanItsFilesIsServed) {
  for (const char* target : {
           "/dashboard/../secret.txt",
           "/dashboard/..%2Fsecret.txt",
           "/dashboard/%2e%2e/secret.txt",
           "/dashboard/linked.svg",  // a symlink out of the folder
           "/dashboard/test/page_test.py",
           "/dashboard/test",
           "/dashboard/",
           "/dashboard",
           "/dashboard/.hidden.js",
           "/dashboard/notes.md",  // not a type the dashboard serves
           "/dashboard/secret.txt",
           "/dashboard/missing.js",
           "/dashboard//app.js",
           "/dashboard/app.js/",
           "/dashboard/app.js\\..\\..\\secret.txt",
           "/secret.txt",
           "/index.html",
       }) {
    auto r = router_.handle(get(target));
    EXPECT_EQ(r.status, 404) << target;
    EXPECT_EQ(r.content_type, "application/problem+json") << target;
    ASSERT_TRUE(json::accept(r.body)) << target;
    EXPECT_EQ(r.body.find("operator's token"), std::string::npos) << target;
  }
  EXPECT_EQ(json::parse(router_.handle(get("/dashboard/missing.js")).body)["detail"],
            "no dashboard file /dashboard/missing.js; the dashboard is at /");
  // A query string is not part of the name.
  EXPECT_EQ(router_.handle(get("/dashboard/app.js?v=2")).status, 200);
}

TEST_F(StaticAssetsTest, OnlyGetAndHead) {
  EXPECT_EQ(router_.handle(get("/", "HEAD")).status, 200);
  for (const char* method : {"POST", "PUT", "DELETE"}) {
    auto r = router_.handle(get("/dashboard/app.js", method));
    EXPECT_EQ(r.status, 405) << method;
    EXPECT_EQ(r.headers["Allow"], "GET") << method;
    EXPECT_EQ(r.content_type, "application/problem+json");
  }
}

TEST_F(StaticAssetsTest, TheGuardStillHoldsAndNoTokenIsNeeded) {
  auto auth = Authorizer::fromYaml(
      "tokens:\n  - {name: dash, token: \"viewer-token-1\", role: viewer}\n", "auth.yaml");
  ASSERT_TRUE(auth);
  Router router(svc_, *auth, "");
  router.setDashboard(&*assets_);
  EXPECT_EQ(router.handle(get("/")).status, 200);         // the page is public
  EXPECT_EQ(router.handle(get("/v1/cell")).status, 401);  // what it calls is not
  auto foreign = get("/");
  foreign.headers["origin"] = "http://evil.example";
  EXPECT_EQ(router.handle(foreign).status, 403);
  auto rebound = get("/");
  rebound.headers["host"] = "evil.example";
  EXPECT_EQ(router.handle(rebound).status, 421);
}

TEST_F(StaticAssetsTest, AMissingFolderOrNoneSetIs404) {
  StaticAssets missing(root_ / "nowhere");
  Router router(svc_, Authorizer::open(), "");
  router.setDashboard(&missing);
  auto r = router.handle(get("/"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(json::parse(r.body)["detail"],
            "the dashboard's files are not installed (the daemon's log names the folder it "
            "serves them from)");
  Router bare(svc_, Authorizer::open(), "");
  EXPECT_EQ(bare.handle(get("/")).status, 404);
  EXPECT_EQ(bare.handle(get("/dashboard/app.js")).status, 404);
  EXPECT_EQ(bare.handle(get("/v1/camera/latest.jpg")).status, 404);  // no camera: no frame
}

TEST(StaticAssets, TheRepositorysDashboardIsServable) {
  // Every file the page is made of has a type the route serves, and none is too large.
  StaticAssets assets(fs::path(RFGRASP_SOURCE_DIR) / "dashboard");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(assets.folder())) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name == "README.md") continue;  // documentation, not part of the page
    ++files;
    auto r = assets.answer(get("/dashboard/" + name), "/dashboard/" + name);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << name;
  }
  EXPECT_GE(files, 3);
  auto index = assets.answer(get("/"), "/");
  ASSERT_TRUE(index);
  EXPECT_NE(index->body.find("<script type=\"module\""), std::string::npos);
}

TEST(StaticAssets, ContentTypesAndTags) {
  EXPECT_EQ(contentTypeFor("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(contentTypeFor("a.png"), "image/png");
  EXPECT_EQ(contentTypeFor("Makefile"), "");
  EXPECT_EQ(contentTypeFor("a.exe"), "");
  EXPECT_EQ(etagOf("x"), etagOf("x"));
  EXPECT_NE(etagOf("x"), etagOf("y"));
  EXPECT_FALSE(etagMatches("", etagOf("x")));
  EXPECT_TRUE(etagMatches(" W/" + etagOf("x") + " ", etagOf("x")));
}

}  // namespace
}  // namespace rfgrasp::api

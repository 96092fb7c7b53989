// `volrender compare` reports the device storage it used, with bench's keys and "storage:" line.
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "run_cli.h"
#include "temp_dir.h"

using vr::test::read_text;
using vr::test::run_volrender;

TEST_CASE("compare prints and writes the storage asked for, with both layouts' device bytes", "[device][bricks][cli]") {
  vr::test::TempDir dir;
  // plume:32 is 16x32x16: 2x4x2 bricks of 8^3, 16x32x16 x 20 bytes dense with stored gradients.
  const std::string common = "compare --procedural plume:32 --width 16 --height 12 --json ";
  auto r = run_volrender(common + dir / "b.json --storage bricks");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\nstorage: bricks, ") != std::string::npos);
  CHECK(r.out.find(" of 16 bricks stored (dense 0.2 MiB, bricks ") != std::string::npos);
  CHECK(r.out.find("\ndense_device_bytes: 163840\n") != std::string::npos);
  CHECK(r.out.find("\nbricks: none") == std::string::npos);
  const auto b = nlohmann::json::parse(read_text(dir / "b.json"));
  CHECK(b["storage"] == "bricks");
  CHECK(b["dense_device_bytes"] == 16 * 32 * 16 * 20);
  REQUIRE(b["brick_device_bytes"].is_number());
  CHECK(b["volume_device_bytes"] == b["brick_device_bytes"]);
  CHECK(b["bricks"]["total"] == 16);
  CHECK(b["bricks"]["occupied"].get<int>() >= 1);
  CHECK(b["bricks"]["occupied"].get<int>() <= 16);
  CHECK(r.out.find("\nbricks: " + std::to_string(b["bricks"]["occupied"].get<int>()) + " of 16 stored\n") != std::string::npos);
  CHECK(b["within_tolerance"] == true);

  r = run_volrender(common + dir / "d.json --storage dense");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\nstorage: dense (dense 0.2 MiB)\ndense_device_bytes: 163840\nbrick_device_bytes: none\nbricks: none\n") !=
        std::string::npos);
  const auto d = nlohmann::json::parse(read_text(dir / "d.json"));
  CHECK(d["storage"] == "dense");
  CHECK(d["volume_device_bytes"] == 16 * 32 * 16 * 20);
  CHECK(d["dense_device_bytes"] == 16 * 32 * 16 * 20);
  CHECK(d["brick_device_bytes"].is_null());  // never planned when dense is asked for
  CHECK(d["bricks"].is_null());
  // The same figures as the images' agreement: the storage changes the layout, not the result.
  CHECK(d["max_abs_error"] == b["max_abs_error"]);
}

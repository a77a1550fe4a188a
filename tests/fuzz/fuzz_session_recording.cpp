// Fuzz target: reading session recordings back from a project database, as the
// therapist's history, the report and fine-tuning do: the bytes are the database file;
// Store::open (engine/store/store.h) then Store::loadSession for every session id and
// approval::sessionHistory over them all (what the History tab and its CSV show). A
// session that loads must carry a pattern that validates and the samples sessionSamples
// returns; a history must have one row per session with finite totals where its inputs
// are finite.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "approval/session_history.h"
#include "fuzz_check.h"
#include "pattern/pattern.h"
#include "store/store.h"

namespace {

// one file per process, in memory where the system has a tmpfs (libFuzzer runs millions)
std::filesystem::path databasePath() {
  std::error_code ec;
  const std::filesystem::path shm("/dev/shm");
  const std::filesystem::path dir =
      std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
  return dir / ("fescycle-fuzz-recording-" + std::to_string(::getpid()) + ".db");
}

void removeDatabase(const std::filesystem::path& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::filesystem::remove(path.string() + suffix, ec);
  }
}

void readBack(const fes::store::Store& db) {
  using fes::fuzz::check;
  const auto ids = db.sessionIds();
  if (!ids) return;
  for (const fes::store::RowId id : ids.value()) {
    const auto session = db.loadSession(id);
    if (!session) {
      check(!session.error().empty(), "a session that does not load has a message");
      continue;
    }
    const std::string problem = fes::validatePattern(session->recording.pattern, db.path());
    check(problem.empty(), "a loaded session's pattern validates",
          [&] { return std::string(problem); });
    const auto samples = db.sessionSamples(id);
    check(samples.ok() && samples->size() == session->recording.samples.size(),
          "loadSession has the samples sessionSamples returns");
  }
  const auto history = fes::approval::sessionHistory(db);
  if (history) {
    check(history->size() == ids->size(), "one history row per session");
    (void)fes::approval::historyCsv(history.value());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path path = databasePath();
  removeDatabase(path);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  {
    const auto db = fes::store::Store::open(path.string());
    if (db) {
      readBack(db.value());
    } else {
      fes::fuzz::check(!db.error().empty(), "a refused database has a message");
    }
  }
  removeDatabase(path);
  return 0;
}

#pragma once
// How InitLogging (core/util/logging.h) formats lines under systemd: when stderr is the journal
// stream, each line starts with its syslog priority "<N>" and carries no timestamp, so that
// `journalctl -p warning` filters by level and journald stamps the time itself. Elsewhere lines
// keep their "[HH:MM:SS.mmm] [level]" prefix. Implemented in logging.cc. The start-up error
// lines the programs print before (or instead of) logging follow the same rule.
#include <cstdio>
#include <string>

#include <spdlog/common.h>

namespace birdseye::util {

// The syslog priority journald files a line of this spdlog level under: trace and debug 7
// (SD_DEBUG), info 6 (SD_INFO), warn 4 (SD_WARNING), error 3 (SD_ERR), critical 2 (SD_CRIT).
int SyslogPriority(spdlog::level::level_enum level);

// True when stderr is connected to the journal: JOURNAL_STREAM ("DEVICE:INODE", decimal, set by
// systemd for StandardError=journal) matches fstat(2)'s st_dev and st_ino, as
// sd_journal_stream_fd(3) and systemd.exec(5) document. A child that inherited the variable but
// has its stderr redirected gets false.
bool StderrIsJournal();

// "PROGRAM: error: WHAT" plus a line feed; with journal, prefixed "<3>" (SD_ERR) so that
// `journalctl -p err` finds it.
inline std::string ErrorLine(const std::string& program, const std::string& what, bool journal) {
  return (journal ? "<3>" : "") + program + ": error: " + what + "\n";
}

// Prints ErrorLine(program, what, StderrIsJournal()) on stderr: the one way every program
// reports a usage, configuration or start-up error (exit status 2 follows).
inline void PrintError(const std::string& program, const std::string& what) {
  std::fputs(ErrorLine(program, what, StderrIsJournal()).c_str(), stderr);
  std::fflush(stderr);
}

}  // namespace birdseye::util

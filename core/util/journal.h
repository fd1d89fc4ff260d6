#pragma once
// How InitLogging (core/util/logging.h) formats lines under systemd: when stderr is the journal
// stream, each line starts with its syslog priority "<N>" and carries no timestamp, so that
// `journalctl -p warning` filters by level and journald stamps the time itself. Elsewhere lines
// keep their "[HH:MM:SS.mmm] [level]" prefix. Implemented in logging.cc.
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

}  // namespace birdseye::util

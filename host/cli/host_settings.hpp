// The environment variables the subdiv program (the CLI) reads itself, read in one place: once,
// when run_cli starts, and passed down to where they are used. The library reads its own
// (engine/src/settings.cpp). docs/settings.md lists them all.
#pragma once

namespace subdiv::host {

struct HostSettings {
  // SUBDIV_NAMED_TEMP=1: outputs are written through the named .NAME.tmp-XXXXXX file even where
  // O_TMPFILE works (for the tests of that fallback and of its removal on signals). Any other
  // value, empty included, is ignored: off.
  bool named_temp = false;
  // SUBDIV_PROGRESS_AFTER: the seconds a job runs before its progress line appears. Read as
  // std::atof reads it: a leading decimal number ("2s" is 2), and text that is not one (empty
  // included) is 0, at once; a negative value is as 0.
  double progress_after_s = 1.0;

  static HostSettings from_environment();
};

}  // namespace subdiv::host

// SIGINT / SIGTERM as a stop request that long loops poll (training, evaluation).
#pragma once

namespace lc::app {

// Installs handlers for SIGINT and SIGTERM that set the stop flag (with SA_RESTART, so blocking socket
// calls go on and the loop stops at its next check), clears the flag, and ignores SIGPIPE.
void install_stop_signals();
// True once SIGINT or SIGTERM arrived after install_stop_signals().
bool stop_requested();

}  // namespace lc::app

#pragma once
// The sim: frame source (node/source.h), built as the plugin birdseye-source-sim.so so that
// birdseye-node does not link the renderer: the node dlopen()s it when a sim: source is asked for.
#include <memory>
#include <string>

#include "node/source.h"

namespace birdseye::sim {

// Opens a sim: source: a zone scene file (every frame of its one camera) or one camera
// (zone=NAME) of a world file, told apart by the file's `kind` key (LoadSimFileKind). Throws
// util::ConfigError naming `text` for a bad parameter or zone, or the file for a bad file.
std::unique_ptr<node::FrameSource> OpenSimSource(const std::string& text, const node::SourceSpec& spec,
                                                 const node::SourceOptions& options);

}  // namespace birdseye::sim

// The plugin's entry point (node::kSourcePluginSymbolV1): serves the kind "sim" with OpenSimSource.
extern "C" const birdseye::node::SourcePluginV1* birdseye_source_plugin_v1();

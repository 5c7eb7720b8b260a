#pragma once
/// @file
/// The plugin ABI version: the loader refuses any library built against another one before
/// calling anything in it. Bump on any change to Component, ports, TypeOps or message layouts.

#define RSOI_SDK_ABI_VERSION 2
#define RSOI_SDK_VERSION_STRING "0.1.0"

// A plugin is compiled against the SDK's ABI; tests override this to build a mismatched plugin.
#ifndef RSOI_PLUGIN_ABI_VERSION
#define RSOI_PLUGIN_ABI_VERSION RSOI_SDK_ABI_VERSION
#endif

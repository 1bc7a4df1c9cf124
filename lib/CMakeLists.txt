# SPDX-License-Identifier: Apache-2.0
# Modules in dependency order; arrows point one way (docs/architecture.md):
#   core <- attitude <- telemetry (the sample types) <- analysis <- report
#   core <- mission (the dictionary); mission + analysis <- mission_methods
#   telemetry + mission <- link (the decoder needs the samples, not the maths)
#   core <- csv (samples from ground tests and analysts)
#   analysis <- sim (a physical model for demos and tests)
add_subdirectory(core)
add_subdirectory(attitude)
add_subdirectory(telemetry)
add_subdirectory(analysis)
add_subdirectory(mission)
add_subdirectory(report)
add_subdirectory(csv)
add_subdirectory(link)
add_subdirectory(sim)
add_subdirectory(store)
add_subdirectory(alerts)
add_subdirectory(jobs)
add_subdirectory(api)
add_subdirectory(daemon)

# exo-launch with fake child processes (/bin/sh): one CTest case per behaviour, label integration.
# Each case runs launcher_test.sh <exo-launch> <case>; every case finishes in a few seconds.
if(NOT TARGET exo-launch)
  return()
endif()

set(exo_launcher_cases
  AllProcessesSucceedExitZeroWithPrefixedOutput=all_succeed
  RequiredFailureStopsTheOthersWithinTheGracePeriod=required_failure
  OptionalFailureLetsTheRunFinishButFailsTheExitCode=optional_failure
  SigintIsForwardedToEveryChildAndLeavesNoOrphans=sigint
  SigtermIsForwardedAsSigterm=sigterm
  ChildIgnoringSigintGetsSigtermThenSigkill=escalation
  SecondSigintSkipsTheGracePeriod=second_sigint
  BadLaunchFilesAreRejectedNamingFileAndKey=bad_files
  VariablesEnvironmentAndSetAreSubstituted=substitution
  DryRunPrintsResolvedCommandsAndStartsNothing=dry_run
  ShippedLocalLaunchFileResolvesAndRuns=local_yaml
  KilledLauncherTakesItsChildrenDown=pdeathsig
  RunEndsWhenTheTerminalProcessExits=terminal
  LeftoverDescendantsAreStoppedAtTheEnd=leftovers
  StaleFastDdsShmFilesOfTheRunAreRemoved=shm
  TransportAndDiscoveryServerReachTheExoPrograms=transport)
# These run the real exo-security, exo-doctor and exo-plant (built with EXO_BUILD_DDS only).
if(TARGET exo-plant)
  list(APPEND exo_launcher_cases
    TheKeystoreReachesTheExoPrograms=security
    ADomainInUseByTheDeviceIsRefusedBeforeAnythingStarts=domain_in_use)
endif()

foreach(entry IN LISTS exo_launcher_cases)
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 test_name)
  list(GET pair 1 case_name)
  add_test(NAME launcher.${test_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:exo-launch> ${case_name})
  set_tests_properties(launcher.${test_name} PROPERTIES LABELS integration TIMEOUT 15)
endforeach()

# Included by CTest after the discovered tests of this folder: their wall time in seconds as COST,
# so that on a fresh build tree `ctest -j2` starts the longest first instead of ending on one of
# them with the other core idle (once a run has written Testing/Temporary/CTestCostData.txt, CTest
# orders by the times it measured). A name that no longer exists is ignored.
set(hilt_slow_tests
  "HiltModbusUnit.ARunsCaptureSidecarHasTheLinksCountersThroughDroppedAndLateReplies=22"
  "HiltModbusUnit.CiAcceptancePassesAndMatchesASerialCaptureOfTheSameRun=18"
  "RtuRecovery/DrillMatrixTest.EndsPassOrAbortedSafely/RtuOneReplyInTwentyLate=7"
  "Drills/DrillMatrixTest.EndsPassOrAbortedSafely/OneReplyInTwentyLate=7"
  "RetryDrillTest.ALineCutOnceInTheSchemeIsRetriedAndTheRunPasses=7"
  "Drills/DrillMatrixTest.EndsPassOrAbortedSafely/HalfOpenMidScheme=6"
  "AclDrills/AclDrillMatrixTest.EndsPassOrAbortedSafely/LinePtyDroppedCommandReplies=7"
  "RtuRecovery/DrillMatrixTest.EndsPassOrAbortedSafely/RtuLostWriteReplies=7"
  "HiltSimRunTest.CiAcceptancePassesOverModbusAndAPty=6"
  "HiltAclRun.CiAcceptancePassesAndRecordsTheControllersIdentity=5"
  "Drills/DrillMatrixTest.EndsPassOrAbortedSafely/JitteredReplies=5")
foreach(entry IN LISTS hilt_slow_tests)
  string(REGEX MATCH "^(.*)=([0-9]+)$" _ "${entry}")
  set(name "${CMAKE_MATCH_1}")
  set(cost "${CMAKE_MATCH_2}")
  # A parameterised case's name ends in its parameter, as gtest_discover_tests spells it.
  string(REGEX REPLACE "^.*/" "" param "${name}")
  set_tests_properties("${name}" "${name}  # GetParam() = ${param}" PROPERTIES COST "${cost}")
endforeach()

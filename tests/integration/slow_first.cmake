# Included by CTest after the discovered tests of this folder: their wall time in seconds as COST,
# so that on a fresh build tree `ctest -j2` starts the longest first instead of ending on one of
# them with the other core idle (once a run has written Testing/Temporary/CTestCostData.txt, CTest
# orders by the times it measured). A name that no longer exists is ignored.
set(hilt_slow_tests
  "HiltModbusUnit.ARunsCaptureSidecarHasTheLinksCountersThroughDroppedAndLateReplies=46"
  "AclDrills/AclDrillMatrixTest.EndsPassOrAbortedSafely/LinePtyDroppedCommandReplies=19"
  "HiltModbusUnit.CiAcceptancePassesAndMatchesASerialCaptureOfTheSameRun=18"
  "RtuRecovery/DrillMatrixTest.EndsPassOrAbortedSafely/RtuLostWriteReplies=17"
  "HiltSimRunTest.CiAcceptancePassesOverModbusAndAPty=17"
  "HiltAclRun.CiAcceptancePassesAndRecordsTheControllersIdentity=17"
  "RtuRecovery/DrillMatrixTest.EndsPassOrAbortedSafely/RtuOneReplyInTwentyLate=12"
  "RetryDrillTest.ALineCutOnceInTheSchemeIsRetriedAndTheRunPasses=11"
  "Drills/DrillMatrixTest.EndsPassOrAbortedSafely/OneReplyInTwentyLate=11"
  "AclDrills/AclDrillMatrixTest.EndsPassOrAbortedSafely/PrefixedOneReplyInTwentyLate=10"
  "AclDrills/AclDrillMatrixTest.EndsPassOrAbortedSafely/LineOneReplyInTwentyLate=10"
  "AclDrills/AclDrillMatrixTest.EndsPassOrAbortedSafely/PrefixedDroppedCommandReplies=10"
  "Drills/DrillMatrixTest.EndsPassOrAbortedSafely/JitteredReplies=10")
foreach(entry IN LISTS hilt_slow_tests)
  string(REGEX MATCH "^(.*)=([0-9]+)$" _ "${entry}")
  set(name "${CMAKE_MATCH_1}")
  set(cost "${CMAKE_MATCH_2}")
  # A parameterised case's name ends in its parameter, as gtest_discover_tests spells it.
  string(REGEX REPLACE "^.*/" "" param "${name}")
  set_tests_properties("${name}" "${name}  # GetParam() = ${param}" PROPERTIES COST "${cost}")
endforeach()

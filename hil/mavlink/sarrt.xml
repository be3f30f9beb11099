<?xml version="1.0"?>
<!-- The sarrt MAVLink dialect: the on-board search runtime (sar-node, an
     onboard-computer component of the vehicle's system) and the harness or
     ground station that feeds it observations. docs/link-protocol.md
     describes the protocol; hil/tests/test_hil_mavlink.cpp checks that the
     code's field layouts, lengths and CRC_EXTRA equal those computed from
     this file. -->
<mavlink>
  <include>common.xml</include>
  <version>3</version>
  <dialect>52</dialect>
  <enums>
    <enum name="SAR_OBSERVATION_KIND">
      <description>What the UAV did in the observed cell.</description>
      <entry value="0" name="SAR_OBSERVATION_KIND_EXPLORED"><description>Explored the cell: detected / injured counts are valid.</description></entry>
      <entry value="1" name="SAR_OBSERVATION_KIND_FLEW_THROUGH"><description>Flew through the cell without exploring it.</description></entry>
      <entry value="2" name="SAR_OBSERVATION_KIND_START"><description>Start of the mission: asks for the first decision.</description></entry>
    </enum>
    <enum name="SAR_PACK_STATE">
      <entry value="0" name="SAR_PACK_STATE_RECEIVING"><description>Pack transfer in progress.</description></entry>
      <entry value="1" name="SAR_PACK_STATE_READY"><description>Pack validated and the runtime initialized: observations are accepted.</description></entry>
      <entry value="2" name="SAR_PACK_STATE_REFUSED"><description>Refused: init_status gives the sarrt::Status.</description></entry>
    </enum>
  </enums>
  <messages>
    <message id="52500" name="SAR_OBSERVATION">
      <description>Harness to node: the result of one action, applied exactly once (by obs_id).</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint32_t" name="obs_id">0 for the start, then 1, 2, ... one per action.</field>
      <field type="int32_t" name="cell">Lattice cell the UAV is in.</field>
      <field type="uint32_t" name="detected">Persons detected in the cell (n_c).</field>
      <field type="uint32_t" name="injured">Injured persons among them (m_c).</field>
      <field type="float" name="time_min" units="min">Mission clock at the end of the action.</field>
      <field type="float" name="explored_fraction">Fraction of the cell explored, (0, 1].</field>
      <field type="uint8_t" name="kind" enum="SAR_OBSERVATION_KIND">What the UAV did.</field>
    </message>
    <message id="52501" name="SAR_DECISION">
      <description>Node to harness: the next action, answering observation obs_id.</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint32_t" name="obs_id">Observation answered.</field>
      <field type="int32_t" name="cell">Next cell (-1 on failure).</field>
      <field type="uint8_t" name="kind">sarrt::ActionKind.</field>
      <field type="uint8_t" name="status">sarrt::Status of the step (0 ok).</field>
      <field type="float" name="expected_cost">Planner's expected cost (person-minutes).</field>
      <field type="float" name="remaining_expected">Expected targets left in unexplored cells.</field>
      <field type="uint32_t" name="iterations">Planner iterations.</field>
      <field type="uint32_t" name="decide_us" units="us">Node time for update and plan.</field>
    </message>
    <message id="52502" name="SAR_PACK_BEGIN">
      <description>Harness to node: starts or resumes a pack session (and the mission's run options).</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint64_t" name="seed">Planner seed.</field>
      <field type="uint32_t" name="size" units="bytes">Pack size.</field>
      <field type="uint32_t" name="crc32">CRC-32 of the whole pack; identifies the session.</field>
      <field type="uint32_t" name="plan_iters">Planner iterations per decision (bounded by the node).</field>
      <field type="uint32_t" name="update_iters">Factorizations per part per update (0: none; bounded by the node).</field>
      <field type="uint8_t" name="strategy">sarrt::Strategy.</field>
    </message>
    <message id="52503" name="SAR_PACK_CHUNK">
      <description>Harness to node: one chunk of the pack of session crc32.</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint32_t" name="crc32">Session (CRC-32 of the pack).</field>
      <field type="uint32_t" name="chunk">Chunk index: bytes [240 chunk, 240 chunk + len).</field>
      <field type="uint8_t" name="len">Bytes in data (240 except for the last chunk).</field>
      <field type="uint8_t[240]" name="data">Pack bytes.</field>
    </message>
    <message id="52504" name="SAR_PACK_ACK">
      <description>Node to harness: selective acknowledgement of session crc32 and the node's state.</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint32_t" name="crc32">Session acknowledged.</field>
      <field type="uint32_t" name="next_missing">Every chunk below this index is held.</field>
      <field type="uint32_t" name="bitmap">Bit k set: chunk next_missing + 1 + k is held.</field>
      <field type="uint32_t" name="acked">Chunk whose arrival this answers (0xFFFFFFFF: a BEGIN).</field>
      <field type="uint32_t" name="observations">Observations the node holds (the next obs_id it expects).</field>
      <field type="uint8_t" name="state" enum="SAR_PACK_STATE">Session state.</field>
      <field type="uint8_t" name="init_status">sarrt::Status of the refusal or of init.</field>
    </message>
  </messages>
</mavlink>

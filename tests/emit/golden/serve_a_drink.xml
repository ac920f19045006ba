<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="ServeADrink">
  <BehaviorTree ID="ServeADrink" action_class="ServingFoodOrDrink">
    <Sequence name="ServeADrink">
      <Timeout name="MoveBaseToCabinet" msec="120000">
        <MoveBase name="MoveBaseToCabinet" toLocation="robotPose-cabinet1: inReachOf door1"/>
      </Timeout>
      <OpenDoor name="OpenCabinetDoor" deviceUsed="robotRightGripper" objectActedOn="door1: hingedTo cabinet1"/>
      <Timeout name="MoveBaseToGraspPose" msec="120000">
        <MoveBase name="MoveBaseToGraspPose" toLocation="robotPose-grasping1: inReachOf bottle1"/>
      </Timeout>
      <SubTree ID="GraspBottle" name="GraspBottle"/>
      <Timeout name="MoveBaseToHandoverPose" msec="120000">
        <MoveBase name="MoveBaseToHandoverPose" toLocation="robotPose-handover1: inReachOf bed1"/>
      </Timeout>
      <Reach name="HandoverObject" toLocation="handPose-handover1: aboveOf bed1"/>
      <OpenGripper name="OpenGripperForHandover" deviceUsed="robotRightGripper"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="GraspBottle" action_class="GraspingSomething">
    <Sequence name="GraspBottle">
      <Reach name="ReachToApproachPose" toLocation="handPose-approachObject: inFrontOf-Generally bottle1"/>
      <OpenGripper name="OpenGripperForGrasping" deviceUsed="robotRightGripper"/>
      <Reach name="ReachForObjectPose" toLocation="handPose-graspObject: inCenterOf bottle1"/>
      <Grasp name="CloseGripperForGrasping" deviceUsed="robotRightGripper" objectActedOn="bottle1"/>
      <Reach name="LiftObjectToApproachPose" toLocation="handPose-approachObject: inFrontOf-Generally bottle1"/>
      <Reach name="ReachToParkingPose" toLocation="parkingpose"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Grasp">
      <input_port name="bodyPartsUsed" type="std::string">the body part used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="deviceUsed" type="std::string">the device used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="objectActedOn" type="std::string">what: an object designator (an object or a class of objects)</input_port>
      <MetadataFields>
        <Metadata description="close the gripper until the object is held"/>
      </MetadataFields>
    </Action>
    <Action ID="MoveBase">
      <input_port name="bodyPartsUsed" type="std::string">the body part used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="deviceUsed" type="std::string">the device used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="toLocation" type="std::string">where: a location designator (its name, then `: relation object` facts)</input_port>
      <MetadataFields>
        <Metadata description="drive the mobile base to a location"/>
      </MetadataFields>
    </Action>
    <Action ID="OpenDoor">
      <input_port name="bodyPartsUsed" type="std::string">the body part used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="deviceUsed" type="std::string">the device used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="objectActedOn" type="std::string">what: an object designator (an object or a class of objects)</input_port>
      <MetadataFields>
        <Metadata description="open an articulated object (door, drawer, cabinet)"/>
      </MetadataFields>
    </Action>
    <Action ID="OpenGripper">
      <input_port name="bodyPartsUsed" type="std::string">the body part used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="deviceUsed" type="std::string">the device used (a side in its name picks the arm and gripper)</input_port>
      <MetadataFields>
        <Metadata description="open the gripper"/>
      </MetadataFields>
    </Action>
    <Action ID="Reach">
      <input_port name="bodyPartsUsed" type="std::string">the body part used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="deviceUsed" type="std::string">the device used (a side in its name picks the arm and gripper)</input_port>
      <input_port name="objectActedOn" type="std::string">what: an object designator (an object or a class of objects)</input_port>
      <input_port name="toLocation" type="std::string">where: a location designator (its name, then `: relation object` facts)</input_port>
      <MetadataFields>
        <Metadata description="move the hand to a pose"/>
      </MetadataFields>
    </Action>
  </TreeNodesModel>
</root>

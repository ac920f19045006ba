<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="ServeADrink">
  <BehaviorTree ID="ServeADrink">
    <Sequence name="ServeADrink">
      <Timeout name="MoveBaseToCabinet" msec="120000">
        <move_base name="MoveBaseToCabinet" toLocation="robotPose-cabinet1"/>
      </Timeout>
      <open_door name="OpenCabinetDoor" deviceUsed="robotRightGripper" objectActedOn="door1"/>
      <Timeout name="MoveBaseToGraspPose" msec="120000">
        <move_base name="MoveBaseToGraspPose" toLocation="robotPose-grasping1"/>
      </Timeout>
      <SubTree ID="GraspBottle" name="GraspBottle"/>
      <Timeout name="MoveBaseToHandoverPose" msec="120000">
        <move_base name="MoveBaseToHandoverPose" toLocation="robotPose-handover1"/>
      </Timeout>
      <reach name="HandoverObject" toLocation="handPose-handover1"/>
      <open_gripper name="OpenGripperForHandover" deviceUsed="robotRightGripper"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="GraspBottle">
    <Sequence name="GraspBottle">
      <reach name="ReachToApproachPose" toLocation="handPose-approachObject"/>
      <open_gripper name="OpenGripperForGrasping" deviceUsed="robotRightGripper"/>
      <reach name="ReachForObjectPose" toLocation="handPose-graspObject"/>
      <grasp name="CloseGripperForGrasping" deviceUsed="robotRightGripper" objectActedOn="bottle1"/>
      <reach name="LiftObjectToApproachPose" toLocation="handPose-approachObject"/>
      <reach name="ReachToParkingPose" toLocation="parkingpose"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="grasp" description="close the gripper until the object is held">
      <input_port name="bodyPartsUsed"/>
      <input_port name="deviceUsed"/>
      <input_port name="objectActedOn"/>
    </Action>
    <Action ID="move_base" description="drive the mobile base to a location">
      <input_port name="bodyPartsUsed"/>
      <input_port name="deviceUsed"/>
      <input_port name="toLocation"/>
    </Action>
    <Action ID="open_door" description="open an articulated object (door, drawer, cabinet)">
      <input_port name="bodyPartsUsed"/>
      <input_port name="deviceUsed"/>
      <input_port name="objectActedOn"/>
    </Action>
    <Action ID="open_gripper" description="open the gripper">
      <input_port name="bodyPartsUsed"/>
      <input_port name="deviceUsed"/>
    </Action>
    <Action ID="reach" description="move the hand to a pose">
      <input_port name="bodyPartsUsed"/>
      <input_port name="deviceUsed"/>
      <input_port name="objectActedOn"/>
      <input_port name="toLocation"/>
    </Action>
  </TreeNodesModel>
</root>

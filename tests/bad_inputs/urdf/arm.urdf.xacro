<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="a.xacro"/><xacro:arm prefix=""/></robot>
